"""The safety pieces on their own: target limits, Ctrl-C handling, the operator's consent."""

import os
import signal

import numpy as np
import pytest

from torchrl_demoaug.hardware import ConsoleOperator, OperatorInterrupt, SafetyLimits


def test_targets_are_speed_capped_then_clipped_into_the_box():
    limits = SafetyLimits(workspace_min=(-0.2, -0.2, 0.01), workspace_max=(0.2, 0.2, 0.3), max_ee_speed=0.25)
    here = np.array([0.0, 0.0, 0.295])
    target, limited = limits.step_target(here, here + [0.05, 0.0, 0.0], period=0.04)
    assert limited and np.allclose(target, [0.01, 0.0, 0.295])  # 0.25 m/s * 40 ms
    target, limited = limits.step_target(here, here + [0.0, 0.0, 0.008], period=0.04)
    assert limited and np.isclose(target[2], 0.3)  # speed fine, but above the lid
    target, limited = limits.step_target(here, here + [0.0, 0.004, -0.003], period=0.04)
    assert not limited and np.allclose(target, here + [0.0, 0.004, -0.003])
    outside = np.array([0.5, 0.0, 0.5])  # an arm found outside the box is only ever sent back into it
    assert limits.contains(limits.step_target(outside, outside, period=0.04)[0])


def test_a_box_without_volume_is_refused():
    with pytest.raises(ValueError, match="min < max"):
        SafetyLimits(workspace_min=(0.0, 0.0, 0.1), workspace_max=(0.1, 0.1, 0.1))


def test_first_ctrl_c_asks_to_stop_second_aborts():
    interrupt = OperatorInterrupt()
    before = signal.getsignal(signal.SIGINT)  # SIG_IGN, not Python's handler, in a process started in the background
    with interrupt.installed():
        os.kill(os.getpid(), signal.SIGINT)
        assert interrupt.requested and interrupt.reason == "Ctrl-C"
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGINT)
    assert signal.getsignal(signal.SIGINT) is before


def test_the_console_operator_moves_only_on_yes():
    answers = iter(["yes", "y", "", "YES "])
    operator = ConsoleOperator(input_function=lambda prompt: next(answers), print_function=lambda message: None)
    assert [operator.confirm_start("plan") for _ in range(4)] == [True, False, False, True]

    def no_terminal(prompt):
        raise EOFError

    assert not ConsoleOperator(input_function=no_terminal).confirm_recovery("reflex")


def test_the_periods_a_capped_target_needs():
    limits = SafetyLimits(max_ee_speed=0.25)  # 1 cm a 40 ms period
    here = np.zeros(3)
    assert limits.periods_to_reach(here, here, period=0.04) == 1  # a step takes at least its period
    assert limits.periods_to_reach(here, here + [0.01, 0.0, 0.0], period=0.04) == 1
    assert limits.periods_to_reach(here, here + [0.03, 0.0, 0.0], period=0.04) == 3  # exactly 3 caps: 3, not 4
    assert limits.periods_to_reach(here, here + [0.0, 0.03, 0.04], period=0.04) == 5
