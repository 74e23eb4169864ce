"""pipeline.interrupt: a signal raises at once outside a deferred block, is only recorded inside one (a second one
raises), a raise that Python swallows is caught by the next check, and the previous handlers come back."""
import os
import signal
import weakref

import pytest

from pipeline import interrupt


def _send(sig):
    os.kill(os.getpid(), sig)


def test_outside_a_deferred_block_a_signal_raises_at_once():
    with interrupt.handling():
        with pytest.raises(interrupt.Interrupted) as e:
            _send(signal.SIGTERM)
        assert e.value.exit_code == 143 and str(e.value) == "interrupted by SIGTERM"


def test_inside_a_deferred_block_a_signal_is_recorded_and_a_second_one_raises():
    with interrupt.handling():
        with interrupt.deferred():
            _send(signal.SIGINT)
            assert interrupt.pending() == signal.SIGINT
            with pytest.raises(interrupt.Interrupted) as e:
                interrupt.check("at t = 1 s", "a rerun resumes")
            assert e.value.exit_code == 130 and str(e.value) == "interrupted by SIGINT at t = 1 s; a rerun resumes"
            with pytest.raises(interrupt.Interrupted):
                _send(signal.SIGTERM)


def test_a_swallowed_raise_is_caught_by_the_next_check(capsys):
    class Obj:
        pass

    with interrupt.handling():
        o = Obj()
        weakref.finalize(o, _send, signal.SIGTERM)
        del o                                  # raised inside a finalizer: Python can only drop it
        assert interrupt.pending() == signal.SIGTERM
        with pytest.raises(interrupt.Interrupted):
            interrupt.check()
    assert "Exception ignored" not in capsys.readouterr().err


def test_the_previous_handlers_come_back():
    before = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    with interrupt.handling():
        assert signal.getsignal(signal.SIGINT) is not before[0]
    assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == before
    assert interrupt.pending() is None
