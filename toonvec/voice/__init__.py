"""The voice drives the face: speech in, Rhubarb's mouth shapes (A-H, X) and a talking face's poses out.

    sound      the speech, decoded to 16 kHz mono by imageio-ffmpeg's ffmpeg
    acoustics  energy, voicing and spectral shape per 10 ms: where speech is, the fallback's cues
    phones     pocketsphinx: phone recognition, or the transcript's words aligned to the speech
    align_chunks      a long transcript aligned in pieces cut at the pauses (one search over a minute finds no path)
    recognise_chunks  the phone loop over a long sound, its pieces shared between the cores
    language   whether the speech is English: the phone loop's vowels against the English model
    transcript Rhubarb's dialog file read into dictionary words
    visemes    phones to mouth shapes, with co-articulation (shapes lead the sound)
    shapes     each mouth shape as a pose of the model's mouth points
    motion     the rest of the face: seeded blinks, head motion, brows on stressed syllables
    poses      all of it as one pose per output frame, for the pipeline
    letters    a tracked mouth read back as the same letters (cue files from a clip)
"""
