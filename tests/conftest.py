"""Test-suite settings shared by every module."""

from __future__ import annotations

from hypothesis import Phase, settings

# Hypothesis's explain phase traces every line a failing example runs to say which parts of
# it matter; on a test that samples 400 000 points with numpy it grew the process to 24 GB and
# the machine killed the run instead of reporting the failure. The failure and its shrunk
# example are reported without it.
settings.register_profile(
    "fluidnav", phases=tuple(p for p in Phase if p is not Phase.explain)
)
settings.load_profile("fluidnav")
