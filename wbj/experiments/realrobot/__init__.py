"""The paper's "real robot" experiment, in simulation: feedforward replay vs feedback control.

Shkolnik & Tedrake (2007, section V.B) recorded the joint trajectories of the hybrid controller in
their simulator and sent them to the real LittleDog as a feedforward command: cases 1–3 went
"quite good". Run *with feedback* on the robot, the cases with a foot in the air did badly: the
stance feet slipped, and feedback latency caused oscillations. This module runs that experiment
as the paper did: the command is **recorded on the nominal robot** (:func:`record`) and replayed
open loop on **robots that differ from it** (:data:`ROBOTS`: leg and body mass ±10 %, the ground
spring ×0.5 and ×2, the servo bandwidth ×0.5, LittleDog's 11 mm ball feet, lower friction),
beside the hybrid controller with feedback on the same differing robot. A replay on the nominal
robot is the recording itself (same deterministic model, same prepared state), so only the rows
on a differing robot test the paper's claim.

* **robot** (:class:`Mismatch` ``robot``): the differing robot, for the whole run (preparation
  included, as the robot is the robot). A lower friction must hold from the start anyway: the
  default model anchors static friction and Bullet keeps a persisting contact's coefficient.
  The controllers keep the nominal model (their Jacobians and COM are the model's).
* **latency** ``d`` [s] of the feedback loop: the controller sees the measured state and the
  reference of ``d / dt`` periods ago, so its command is the undelayed loop's, ``d`` late (a ring
  buffer of :class:`~wbj.sim.state.MeasuredState`; before ``d`` has passed, the state and
  reference at the case start). Delaying the state alone (as an earlier version did) compared an
  old state with a new reference, an error of about ``K d`` times the motion's amplitude that
  the set-up made. An open-loop replay has no feedback: latency does not enter it.
* **servo delay** (``SimConfig.servo_delay``): a delay inside the servo's position loop itself,
  ``q' -> qd_cmd + ω (q_cmd − q(t − delay))``: the mechanism the paper names for oscillation,
  latency in a stiff loop. It acts on feedback and replay alike. Each run reports its
  oscillation (:func:`oscillation`): the RMS of the joint angles' part faster than a 20 ms moving
  average, the joint where it is largest and its frequency.

The *feedforward* mode (:func:`replay`) prepares the robot with the same protocol, then sends the
recorded servo command ``q_cmd[k]`` with ``qd_cmd[k] = (q_cmd[k] - q_cmd[k-1]) / dt`` (its finite
difference; ``q_cmd[-1]`` is the command the preparation ended with). The recording is simulated
for the whole case even if it falls, so that there is a command for every sample.

Every run is measured the same way as :func:`wbj.simulation.run` (same tracked point, fall
detection, stop ``protocol.stop_after_fall`` after a fall, :class:`~wbj.results.SimResult`).
``python -m wbj realrobot`` runs the grid of :func:`experiment` and writes the table and figure.
The grid is a two-stage study on the engine (:mod:`wbj.experiments.study`): stage 1, kind
``"realrobot-feedback"``, the feedback runs, among them each case's recording (its command kept
in the store, ``results/<key>.npz``); stage 2, kind ``"realrobot-replay"``, the replays, each
naming its recording's key (so a replay's key changes with its recording). ``--scheduler``,
``--workers`` (``--processes``), ``--store``.

The package: :mod:`~.robots` (the mismatches, the grid, the row), :mod:`~.runs` (feedback,
recording, replay, oscillation), :mod:`~.stages` (the two-stage study), :mod:`~.tables` (the
files), :mod:`~.cli` (the command line).
"""

from __future__ import annotations

from wbj.experiments.realrobot.cli import (
    main,
)
from wbj.experiments.realrobot.robots import (
    CONTROLLER,
    FEEDBACK,
    FEEDFORWARD,
    FULL_GRID,
    NOMINAL,
    QUICK_GRID,
    ROBOTS,
    Grid,
    Mismatch,
    Recording,
    RowResult,
)
from wbj.experiments.realrobot.runs import (
    Oscillation,
    feedback_run,
    finite_difference_velocity,
    oscillation,
    oscillation_of,
    record,
    replay,
)
from wbj.experiments.realrobot.stages import (
    FEEDBACK_KIND,
    REPLAY_KIND,
    Command,
    Planned,
    command_path,
    experiment,
    feedback_study,
    plan,
    recording_keys,
    replay_study,
    run_feedback,
    run_replay,
)
from wbj.experiments.realrobot.tables import (
    csv_text,
    markdown_text,
    write_outputs,
)

__all__ = [
    "CONTROLLER",
    "FEEDBACK",
    "FEEDBACK_KIND",
    "FEEDFORWARD",
    "FULL_GRID",
    "NOMINAL",
    "QUICK_GRID",
    "REPLAY_KIND",
    "ROBOTS",
    "Command",
    "Grid",
    "Mismatch",
    "Oscillation",
    "Planned",
    "Recording",
    "RowResult",
    "command_path",
    "csv_text",
    "experiment",
    "feedback_run",
    "feedback_study",
    "finite_difference_velocity",
    "main",
    "markdown_text",
    "oscillation",
    "oscillation_of",
    "plan",
    "record",
    "recording_keys",
    "replay",
    "replay_study",
    "run_feedback",
    "run_replay",
    "write_outputs",
]
