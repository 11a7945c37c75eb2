"""The progress bar (conica.calib.progress): drawn on a terminal, silent otherwise."""

from __future__ import annotations

import io

from conica.calib.progress import Progress


class FakeTerminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_draws_in_place_on_a_terminal():
    stream = FakeTerminal()
    with Progress(4, "detecting corners", stream=stream) as bar:
        for _ in range(4):
            bar.advance()
    text = stream.getvalue()
    assert text.count("\r") == 5 and text.endswith("\n")
    assert "detecting corners [" in text and "4/4" in text
    assert "#" * Progress.WIDTH in text.splitlines()[-1].split("\r")[-1]


def test_silent_when_piped_or_quiet():
    piped = io.StringIO()
    with Progress(3, "x", stream=piped) as bar:
        bar.advance(3)
    quiet = FakeTerminal()
    with Progress(3, "x", quiet=True, stream=quiet) as bar:
        bar.advance(3)
    assert piped.getvalue() == "" and quiet.getvalue() == ""
