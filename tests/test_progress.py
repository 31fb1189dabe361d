"""The progress bar shows on a terminal only; lines pass either way."""

import io

from roledrake.output.progress import Progress


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_no_bar_when_the_stream_is_not_a_terminal():
    stream = io.StringIO()
    with Progress(3, "run", stream=stream) as bar:
        assert not bar.shown
        bar.update()
        bar.write("episode 1/3")
        bar.update(2)
    assert stream.getvalue() == "episode 1/3\n"


def test_a_bar_with_eta_on_a_terminal():
    stream = Terminal()
    with Progress(3, "run", stream=stream) as bar:
        assert bar.shown
        bar.update()
        bar.write("episode 1/3")
    text = stream.getvalue()
    assert "episode 1/3\n" in text
    assert "1/3" in text and "<" in text and "\r" in text   # elapsed<ETA
