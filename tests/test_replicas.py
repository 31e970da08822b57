"""Replicas (issue 26): a run repeated from a start perturbed by a seeded, physically negligible
amount, so that round-off is measured as the uncertainty it is."""

from __future__ import annotations

import numpy as np
import pytest

import wbj
from wbj.cases import paper_case
from wbj.experiments.study import study_from_mapping
from wbj.protocol import REPLICA_SCALE, Protocol, replica_offset

SHORT = Protocol(settle_time=0.2, shift_time=0.2, shift_hold=0.05, lift_time=0.2,
                 lift_hold=0.05, max_case_time=0.3)  # fmt: skip


def test_replica_zero_is_the_run_itself_bit_for_bit():
    plain = wbj.simulate(paper_case(1), "hybrid", protocol=SHORT)
    zero = wbj.simulate(paper_case(1), "hybrid", protocol=Protocol(**{**SHORT.__dict__,
                                                                       "replica": 0}))  # fmt: skip
    assert np.array_equal(plain.actual, zero.actual) and np.array_equal(plain.q_a, zero.q_a)


def test_a_replica_moves_the_run_by_a_negligible_amount():
    short = Protocol(**{**SHORT.__dict__, "replica": 1})
    plain = wbj.simulate(paper_case(1), "hybrid", protocol=SHORT)
    again = wbj.simulate(paper_case(1), "hybrid", protocol=short)
    assert not np.array_equal(plain.q_a, again.q_a)  # it is another sample
    # [rad] the start moved by ~1e-9 rad; over 0.3 s the joints stay within 1e-6 rad
    assert np.max(np.abs(plain.q_a - again.q_a)) < 1e-6
    assert again.fell == plain.fell


def test_replica_offsets_are_seeded_small_and_distinct():
    assert np.array_equal(replica_offset(0), np.zeros(12))
    one, two = replica_offset(1), replica_offset(2)
    assert np.array_equal(one, replica_offset(1))  # the same on every call
    assert not np.array_equal(one, two)
    assert 0 < np.max(np.abs(one)) < 10 * REPLICA_SCALE


@pytest.mark.parametrize("bad", [-1, 1.5, True, "1"])
def test_a_bad_replica_is_refused(bad):
    with pytest.raises(ValueError, match="replica must be an integer >= 0"):
        Protocol(replica=bad)


def test_a_study_varies_the_replica():
    study = study_from_mapping({"cases": [1], "vary": {"replica": [0, 1, 2]}})
    assert [r.run_protocol().replica for r in study.runs] == [0, 1, 2]
    assert len({r.inputs()["protocol"]["replica"] for r in study.runs}) == 3
    with pytest.raises(ValueError, match="replica"):
        study_from_mapping({"cases": [1], "vary": {"replica": [-1]}})
