"""Staging a permission error when the tests run as root (as CI does here)."""

from __future__ import annotations

import os
import shutil

import pytest

#: Root reads every file; without these two capabilities it obeys file modes like anyone else.
WITHOUT_DAC = ["setpriv", "--bounding-set", "-dac_override,-dac_read_search", "--inh-caps=-dac_override,-dac_read_search", "--"]


def unprivileged_prefix() -> list[str]:
    """A command prefix under which file modes are enforced (empty when not root)."""
    if os.geteuid() != 0:
        return []
    if shutil.which("setpriv") is None:
        pytest.skip("running as root without setpriv (util-linux): a permission error cannot be staged")
    return WITHOUT_DAC
