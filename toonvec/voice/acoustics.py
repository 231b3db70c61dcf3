"""The speech's own acoustics, every 10 ms: loudness, voicing and spectral shape.

They say where speech is (the recogniser also hears phones in silence and noise), which syllables
are stressed (the brows), and, for speech the English model does not know, give the mouth by
themselves: the language-independent fallback of :func:`fallback_letters`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .sound import RATE, Speech

#: Analysis hop and window (the recogniser's 100 frames a second).
HOP = RATE // 100
WINDOW = 400
#: Speech is this far above the file's noise floor (its quietest tenth), and above an absolute floor.
ABOVE_FLOOR_DB = 12.0
SILENT_DB = -55.0
#: Voicing: normalised autocorrelation peak at a pitch lag (60-400 Hz) above this.
VOICED = 0.45
#: The window's taper is made up for down to this share of it (a 125 Hz voice's lag); further, a
#: frame of noise would be lifted into voicing.
TAPER_FLOOR = 0.5
#: Gaps shorter than this inside speech are bridged, bursts shorter than this dropped (frames).
BRIDGE, SPECK = 8, 5
#: Speech needs this many voiced frames (0.15 s) to be speech and not noise.
MIN_VOICED = 15


@dataclass(frozen=True, slots=True)
class Acoustics:
    """Per 10 ms frame: level (dBFS), voicing (0..1), spectral centroid (Hz), and whether it is speech
    (voicing and centroid are measured on speech only, 0 elsewhere)."""

    level: np.ndarray
    voicing: np.ndarray
    centroid: np.ndarray
    active: np.ndarray

    @property
    def has_speech(self) -> bool:
        return int(np.count_nonzero(self.active & (self.voicing > VOICED))) >= MIN_VOICED


def measure(speech: Speech) -> Acoustics:
    """The frames' measures and where speech is."""
    frames = framed(speech)
    level, active = loudness(frames)
    voicing, centroid = spectral(frames, active)
    return Acoustics(level, voicing, centroid, active)


def framed(speech: Speech) -> np.ndarray:
    """The sound's 10 ms frames, each ``WINDOW`` samples, their mean taken off (a view where it can be)."""
    x = speech.samples.astype(np.float64) / 32768.0
    count = max(1, (len(x) - WINDOW) // HOP + 1)
    padded = np.pad(x, (0, max(0, (count - 1) * HOP + WINDOW - len(x))))
    frames = np.lib.stride_tricks.sliding_window_view(padded, WINDOW)[::HOP][:count]
    return frames - frames.mean(axis=1, keepdims=True)


def loudness(frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each frame's level (dBFS) and whether it is speech: all that cutting the sound into pieces
    needs, so the recogniser can start while :func:`spectral` runs on another core."""
    level = 10.0 * np.log10(np.mean(frames**2, axis=1) + 1e-12)
    floor = float(np.percentile(level, 10))
    return level, _cleaned(level > max(floor + ABOVE_FLOOR_DB, SILENT_DB))


def spectral(frames: np.ndarray, active: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Voicing (0..1) and spectral centroid (Hz) of the speech's frames (0 elsewhere: nothing reads
    them outside speech, and a minute's pauses are a quarter of its frames)."""
    voicing, centroid = np.zeros(len(frames)), np.zeros(len(frames))
    on = np.flatnonzero(active)
    if not on.size:
        return voicing, centroid
    windowed = frames[on] * np.hanning(WINDOW)
    spectrum = np.abs(np.fft.rfft(windowed, n=512, axis=1)) ** 2
    freqs = np.fft.rfftfreq(512, 1.0 / RATE)
    centroid[on] = (spectrum @ freqs) / (spectrum.sum(axis=1) + 1e-12)
    # Autocorrelation from the power spectrum (Wiener-Khinchin), normalised by the zero lag and by
    # the window's own (whose taper leaves a 100 Hz voice a third of its peak: a man's voiced frames
    # read as unvoiced, and a read sentence of LibriVox's as no speech at all).
    auto = np.fft.irfft(np.abs(np.fft.rfft(windowed, n=1024, axis=1)) ** 2, axis=1)
    lo, hi = RATE // 400, RATE // 60
    taper = np.correlate(np.hanning(WINDOW), np.hanning(WINDOW), mode="full")[WINDOW - 1 :]
    taper = np.maximum(taper[lo:hi] / taper[0], TAPER_FLOOR)
    voicing[on] = np.clip((auto[:, lo:hi] / taper).max(axis=1) / (auto[:, 0] + 1e-12), 0.0, 1.0)
    return voicing, centroid


def _cleaned(active: np.ndarray) -> np.ndarray:
    """Short gaps bridged, then specks dropped: a stop's closure is speech, a click is not."""
    out = active.copy()
    for value, shortest in ((False, BRIDGE), (True, SPECK)):
        start = None
        for i in range(len(out) + 1):
            inside = i < len(out) and out[i] == value
            if inside and start is None:
                start = i
            elif not inside and start is not None:
                interior = start > 0 and i < len(out) if value is False else True
                if i - start < shortest and interior:
                    out[start:i] = not value
                start = None
    return out


def stressed(acoustics: Acoustics, *, gap: int = 45, above_db: float = 4.0) -> list[int]:
    """Frames of stressed syllables: the loudest voiced peak of each stretch, ``above_db`` over the
    speech's median level, at least ``gap`` frames after the last."""
    a = acoustics
    voiced = a.active & (a.voicing > VOICED)
    if not voiced.any():
        return []
    smooth = np.convolve(np.where(voiced, a.level, -120.0), np.ones(7) / 7.0, mode="same")
    median = float(np.median(a.level[voiced]))
    peaks: list[int] = []
    for i in range(1, len(smooth) - 1):
        if voiced[i] and smooth[i] >= smooth[i - 1] and smooth[i] > smooth[i + 1] and smooth[i] > median + above_db:
            if peaks and i - peaks[-1] < gap:
                if smooth[i] > smooth[peaks[-1]]:
                    peaks[-1] = i
                continue
            peaks.append(i)
    return peaks


def fallback_letters(acoustics: Acoustics) -> list[str]:
    """A mouth shape per frame from the sound alone, for speech in any language.

    Quiet is rest (X); a short dip between loud voiced frames is a closure (A); loud voiced frames
    open with loudness (B, C, D), rounded (F) when the spectrum's weight is low, as in o and u;
    unvoiced friction (a high centroid) shows the teeth (B).
    """
    a = acoustics
    out = ["X"] * len(a.level)
    speech = a.level[a.active]
    if speech.size == 0:
        return out
    top = float(np.percentile(speech, 95))
    for i in np.flatnonzero(a.active):
        below = top - a.level[i]
        if a.voicing[i] <= VOICED:
            out[i] = "B" if a.centroid[i] > 2500 else "A" if below > 18 else "B"
        elif a.centroid[i] < 700 and below < 12:
            out[i] = "F"
        else:
            out[i] = "D" if below < 4 else "C" if below < 12 else "B"
    return out
