"""The bare metric functions on arrays: golden values worked out by hand (docs/method.md §4.3)."""

import math

import numpy as np
import pytest

import hindsight as hs


def test_choice_probabilities_are_the_luce_shepard_rule():
    # exp(0) : exp(ln 3) = 1 : 3
    p = hs.choice_probabilities([0.0, math.log(3.0)], beta=1.0)
    assert p == pytest.approx([0.25, 0.75], abs=1e-15)
    # beta = 2 squares the odds: 1 : 9
    assert hs.choice_probabilities([0.0, math.log(3.0)], beta=2.0) == pytest.approx([0.1, 0.9])
    # beta = 0: uniform
    assert hs.choice_probabilities([5.0, -3.0, 1.0], beta=0.0).tolist() == [1 / 3] * 3


def test_choice_probabilities_of_rows_are_each_rows_own():
    rewards = np.array([[0.0, math.log(3.0)], [1.0, 1.0]])
    p = hs.choice_probabilities(rewards)
    assert p.shape == (2, 2)
    assert p[0] == pytest.approx([0.25, 0.75])
    assert p[1].tolist() == [0.5, 0.5]


def test_choice_probabilities_do_not_overflow_on_large_rewards():
    p = hs.choice_probabilities([1e4, 1e4 - math.log(3.0)])
    assert p == pytest.approx([0.75, 0.25])


def test_grm_and_rm_by_hand():
    # r = (1, 2, 0.5), executed 0, best 1.
    # P = (e, e^2, e^0.5) / (e + e^2 + e^0.5): P_best - P_exec = (e^2 - e) / (e + e^2 + e^0.5)
    e = math.e
    expected = (e**2 - e) / (e + e**2 + math.sqrt(e))  # 0.39730782...
    assert hs.grm([1.0, 2.0, 0.5], 0) == pytest.approx(expected, rel=1e-14)
    assert expected == pytest.approx(0.3973078216, abs=1e-10)
    assert hs.rm([1.0, 2.0, 0.5], 0) == 1.0
    assert hs.rm([1.0, 2.0, 0.5], 2) == 1.5


def test_regret_is_exactly_zero_when_the_executed_candidate_ties_the_best():
    assert hs.grm([2.0, 2.0, 1.0], 1) == 0.0
    assert hs.rm([2.0, 2.0, 1.0], 1) == 0.0
    r = hs.regret([2.0, 2.0, 1.0], 1)
    assert r["best"] == 0  # ties go to the lowest index
    assert r["executed"] == 1


def test_one_candidate_and_beta_zero_give_no_regret():
    assert hs.grm([3.0], 0) == 0.0
    assert hs.rm([3.0], 0) == 0.0
    assert hs.grm([1.0, 5.0], 0, beta=0.0) == 0.0
    assert hs.rm([1.0, 5.0], 0) == 4.0


def test_regret_of_a_clear_mistake_approaches_one():
    assert hs.grm([-1e4, 1e4], 0) == pytest.approx(1.0, abs=1e-300)


def test_regret_fields_by_hand():
    r = hs.regret([0.0, math.log(3.0)], 0)
    assert r["rm"] == pytest.approx(math.log(3.0))
    assert r["grm"] == pytest.approx(0.5)
    assert (r["p_exec"], r["p_best"]) == pytest.approx((0.25, 0.75))
    assert (r["r_exec"], r["r_best"], r["best"]) == (0.0, math.log(3.0), 1)


def test_rows_of_rewards_are_scored_row_by_row():
    rewards = np.array([[1.0, 2.0, 0.5], [2.0, 2.0, 1.0], [0.0, 3.0, 1.0]])
    executed = np.array([0, 1, 2])
    g = hs.grm(rewards, executed)
    r = hs.rm(rewards, executed)
    assert g.shape == r.shape == (3,)
    for i in range(3):
        assert g[i] == hs.grm(rewards[i], int(executed[i]))
        assert r[i] == hs.rm(rewards[i], int(executed[i]))
    assert r.tolist() == [1.0, 0.0, 2.0]
    table = hs.regret(rewards, executed)
    assert table["best"].tolist() == [1, 0, 1]
    assert table["grm"].tolist() == g.tolist()


def test_numpy_integer_indices_are_accepted():
    assert hs.rm(np.array([1.0, 2.0]), np.int64(0)) == 1.0


# Displacement: human observed at (h, 1) for h = 1, 2, 3. Mode 0 is off by
# (0, 1), (0, 2), (0, 3) (distances 1, 2, 3); mode 1 by (3, 4) at every row
# (distance 5). Mode 1 is the most likely.
OBSERVED = np.array([[1.0, 1.0], [2.0, 1.0], [3.0, 1.0]])
MODES = np.stack([OBSERVED + [[0, 1], [0, 2], [0, 3]], OBSERVED + [3.0, 4.0]])
PROBS = np.array([0.3, 0.7])


def test_ade_fde_of_the_most_likely_mode_by_hand():
    assert hs.ade(MODES, PROBS, OBSERVED) == pytest.approx(5.0, abs=1e-15)
    assert hs.fde(MODES, PROBS, OBSERVED) == pytest.approx(5.0, abs=1e-15)


def test_min_ade_min_fde_take_the_best_of_the_k_most_probable():
    assert hs.min_ade(MODES, PROBS, OBSERVED, k=2) == pytest.approx(2.0)  # (1 + 2 + 3) / 3
    assert hs.min_fde(MODES, PROBS, OBSERVED, k=2) == pytest.approx(3.0)
    # k = 1: only the most likely mode (mode 1)
    assert hs.min_ade(MODES, PROBS, OBSERVED, k=1) == pytest.approx(5.0)
    # k beyond M: every mode
    assert hs.min_ade(MODES, PROBS, OBSERVED) == pytest.approx(2.0)


def test_a_mask_drops_unobserved_rows():
    mask = np.array([1, 1, 0])
    assert hs.min_ade(MODES, PROBS, OBSERVED, mask, k=2) == pytest.approx(1.5)  # (1 + 2) / 2
    assert hs.min_fde(MODES, PROBS, OBSERVED, mask, k=2) == pytest.approx(2.0)  # at row 1
    d = hs.displacement(MODES, PROBS, OBSERVED, mask, k=2)
    assert d["observed_rows"] == 2
    assert d["last_observed_row"] == 1
    assert d["most_likely_mode"] == 1


def test_without_a_mask_nan_rows_are_unobserved():
    observed = OBSERVED.copy()
    observed[2] = np.nan
    assert hs.min_fde(MODES, PROBS, observed, k=2) == pytest.approx(2.0)
    assert hs.min_ade(MODES, PROBS, observed, k=2) == pytest.approx(1.5)


def test_no_observed_row_has_no_displacement():
    nothing = np.full((3, 2), np.nan)
    assert math.isnan(hs.ade(MODES, PROBS, nothing))
    assert hs.displacement(MODES, PROBS, OBSERVED, np.zeros(3)) is None


def test_trfd_by_hand():
    # 3 of 5 predicted rewards exceed 2.5: q = 0.6, not above 1 - p = 0.8
    assert hs.trfd([1, 2, 3, 4, 5], 2.5, p=0.2) == {"q": 0.6, "flagged": False, "predicted": 5}
    # worse than every prediction: q = 1 > 0.8
    assert hs.trfd([1, 2, 3, 4, 5], 0.5) == {"q": 1.0, "flagged": True, "predicted": 5}
    # equal rewards do not count (strictly greater)
    assert hs.trfd([1.0, 1.0, 1.0], 1.0)["q"] == 0.0
    # p = 0.5 flags q > 0.5
    assert hs.trfd([1, 2, 3, 4, 5], 2.5, p=0.5)["flagged"] is True
    assert hs.trfd([], 1.0) is None


def test_overlap_by_hand():
    assert hs.overlap(["a", "b", "c", "d"], ["b", "d", "x"]) == 0.5
    assert hs.overlap(["b", "d", "x"], ["a", "b", "c", "d"]) == pytest.approx(2 / 3)
    assert hs.overlap([1, 2, 2, 3], [2, 3]) == pytest.approx(2 / 3)  # duplicates count once
    assert math.isnan(hs.overlap([], ["a"]))


def test_spearman_by_hand():
    assert hs.spearman([1, 2, 3, 4], [10, 20, 30, 40]) == pytest.approx(1.0)
    assert hs.spearman([1, 2, 3, 4], [4, 3, 2, 1]) == pytest.approx(-1.0)
    # ties take the average rank: ranks (1, 2.5, 2.5, 4) against (1, 2, 3, 4) -> sqrt(0.9)
    assert hs.spearman([1, 2, 2, 3], [1, 2, 3, 4]) == pytest.approx(math.sqrt(0.9))
    # pairs with a NaN are dropped; a constant ranking has no correlation
    assert hs.spearman([1, np.nan, 3, 4], [1, 5, 3, 4]) == pytest.approx(1.0)
    assert math.isnan(hs.spearman([1, 1, 1], [1, 2, 3]))
