"""Progress lines: content, throttling (terminal and log), silence for short runs and with quiet=True."""
import io
import re

import pytest

from assessment.runs.progress import LOG_INTERVAL_S, Progress, format_duration
from assessment.runs.sweep import run_sweep
from tests.assessment.sweep_dummies import make_points, polynomial


class FakeClock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


class TerminalStream(io.StringIO):
    def isatty(self):
        return True


def _progress(tty_stream=False, **kw):
    clock, stream = FakeClock(), TerminalStream() if tty_stream else io.StringIO()
    return Progress(stream=stream, clock=clock, **kw), clock, stream


def _elapsed_s(line):
    h, m, s = re.search(r"elapsed (\d+):(\d\d):(\d\d)", line).groups()
    return 3600 * int(h) + 60 * int(m) + int(s)


@pytest.mark.parametrize("seconds, text", [(0, "0:00:00"), (59.4, "0:00:59"), (61, "0:01:01"),
                                           (3600 * 27 + 5, "27:00:05"), (-3, "0:00:00")])
def test_format_duration(seconds, text):
    assert format_duration(seconds) == text


def test_line_content_and_remaining_time_estimate():
    prog, clock, stream = _progress(delay_s=0.0)
    prog.start(10)
    for k in range(3):
        clock.t += 2.0
        prog.update(ok=(k != 1))
    # hand computation: 3 points in 6 s -> 2 s per point, 7 left -> 14 s remaining
    last = stream.getvalue().splitlines()[-1]
    assert last == "progress: 3/10 points (30.0 %), 1 failed, elapsed 0:00:06, remaining ~0:00:14"


def test_points_from_the_store_take_no_time_in_the_estimate():
    prog, clock, stream = _progress(delay_s=0.0)
    prog.start(10, reused=6, reused_failed=1)
    clock.t += 5.0
    prog.update(ok=True)
    # 1 point computed in 5 s, 3 left -> 15 s (not 7 done in 5 s -> 2.1 s)
    assert stream.getvalue().splitlines()[-1] == ("progress: 7/10 points (70.0 %), 1 failed, "
                                                  "6 from store, elapsed 0:00:05, remaining ~0:00:15")


def test_lines_on_a_terminal_are_throttled_to_one_per_interval():
    prog, clock, stream = _progress(tty_stream=True, delay_s=0.0, interval_s=1.0)
    prog.start(1000)
    for _ in range(1000):  # 1000 points in 5 s: at most one line per second -> 5 or 6 lines
        clock.t += 0.005
        prog.update(ok=True)
    lines = stream.getvalue().splitlines()
    assert 5 <= len(lines) <= 6
    assert all(re.fullmatch(r"progress: [^\r\x1b]+", line) for line in lines)  # no TTY control


def test_short_runs_are_silent_and_long_ones_end_with_a_final_line():
    prog, clock, stream = _progress(delay_s=3.0)
    prog.start(2)
    clock.t += 1.0
    prog.update(True)
    clock.t += 1.0
    prog.update(True)
    prog.close()
    assert stream.getvalue() == ""
    prog, clock, stream = _progress(delay_s=3.0)
    prog.start(2)
    clock.t += 4.0
    prog.update(True)
    clock.t += 0.5  # within the interval: no line of its own, but close() reports the end
    prog.update(False)
    prog.close()
    assert stream.getvalue().splitlines()[-1].startswith("progress: 2/2 points (100.0 %), 1 failed")


def test_tick_reports_while_a_long_point_runs():
    prog, clock, stream = _progress(delay_s=3.0)
    prog.start(4)
    clock.t += 3.2  # past the 3 s delay; shown rounded to whole seconds
    prog.tick()
    assert stream.getvalue() == "progress: 0/4 points (0.0 %), 0 failed, elapsed 0:00:03, remaining unknown\n"


def test_quiet_writes_nothing():
    prog, clock, stream = _progress(delay_s=0.0, quiet=True)
    prog.start(3)
    for _ in range(3):
        clock.t += 10.0
        prog.update(False)
        prog.tick()
    prog.close()
    assert stream.getvalue() == "" and prog.failed == 3


def test_sweep_drives_the_progress():
    stream = io.StringIO()
    run_sweep(make_points(4, modes={2: "raise"}), polynomial, jobs=2,
              progress=Progress(stream=stream, delay_s=0.0, interval_s=0.0))
    last = stream.getvalue().splitlines()[-1]
    assert last.startswith("progress: 4/4 points (100.0 %), 1 failed, elapsed")


def test_a_log_gets_a_line_per_finished_point_and_intermediate_lines_at_most_every_30_s():
    """Not a terminal (a log file, CI): the sweep ticks every second while points of 25-70 s run; a line
    comes for each finished point, and between them at most one per LOG_INTERVAL_S."""
    assert LOG_INTERVAL_S == 30.0
    prog, clock, stream = _progress(delay_s=3.0, interval_s=1.0)     # io.StringIO: not a terminal
    prog.start(4)
    finish_at = {25: True, 95: False, 100: True, 170: True}
    for _ in range(170):
        clock.t += 1.0
        elapsed = round(clock.t - 100.0)
        if elapsed in finish_at:
            prog.update(finish_at[elapsed])
        else:
            prog.tick()
    prog.close()
    lines = stream.getvalue().splitlines()
    # hand timeline: 3 (delay over, 0 done), 25 (point), 55, 85 (30 s apart), 95, 100 (points),
    # 130, 160 (intermediate), 170 (point, the final counts: close() adds nothing)
    assert [_elapsed_s(line) for line in lines] == [3, 25, 55, 85, 95, 100, 130, 160, 170]
    assert [line.split(" points")[0] for line in lines] == [
        "progress: 0/4", "progress: 1/4", "progress: 1/4", "progress: 1/4", "progress: 2/4", "progress: 3/4",
        "progress: 3/4", "progress: 3/4", "progress: 4/4"]
    assert lines[-1].startswith("progress: 4/4 points (100.0 %), 1 failed")


def test_a_log_gets_every_finished_point_however_quick():
    prog, clock, stream = _progress(delay_s=0.0, interval_s=1.0)
    prog.start(50)
    for _ in range(50):
        clock.t += 0.01
        prog.update(True)
    prog.close()
    lines = stream.getvalue().splitlines()
    assert [int(line.split()[1].split("/")[0]) for line in lines] == list(range(1, 51))


def test_a_terminal_gets_intermediate_lines_every_interval():
    prog, clock, stream = _progress(tty_stream=True, delay_s=3.0, interval_s=1.0)
    prog.start(2)
    for _ in range(10):
        clock.t += 1.0
        prog.tick()
    assert [_elapsed_s(line) for line in stream.getvalue().splitlines()] == [3, 4, 5, 6, 7, 8, 9, 10]


@pytest.mark.parametrize("tty, expected", [(True, [3, 4, 5, 6, 7, 8, 9, 10]), (False, [3])])
def test_tty_given_explicitly_overrides_the_stream(tty, expected):
    prog, clock, stream = _progress(delay_s=3.0, interval_s=1.0, tty=tty)     # io.StringIO: not a terminal
    prog.start(2)
    for _ in range(10):
        clock.t += 1.0
        prog.tick()
    assert [_elapsed_s(line) for line in stream.getvalue().splitlines()] == expected


def test_the_default_stream_is_asked_whether_it_is_a_terminal(monkeypatch):
    clock = FakeClock()
    for stream, expected in ((TerminalStream(), 8), (io.StringIO(), 1)):
        monkeypatch.setattr("sys.stderr", stream)
        prog = Progress(clock=clock, delay_s=3.0, interval_s=1.0)   # stream None: sys.stderr when it starts
        prog.start(2)
        for _ in range(10):
            clock.t += 1.0
            prog.tick()
        assert len(stream.getvalue().splitlines()) == expected
