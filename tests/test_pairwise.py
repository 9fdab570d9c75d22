"""The pairwise critic of the joint action (modules/pairwise.py) against brute force over a tiny action."""

from itertools import product

import pytest
import torch

from rsma_torchrl.modules.pairwise import PairwiseLayout, critic_outputs

NVEC = (3, 2, 4, 2, 2)  # the first three are the flight branches


def onehot(index):
    return torch.cat([torch.nn.functional.one_hot(torch.tensor(i), n) for i, n in zip(index, NVEC)]).double()


def table_cell(layout, values, b, i, c, k):
    """The value of options (i, k) of branches (b, c) in the pair's table, read off the outputs by hand."""
    offset = sum(NVEC)
    for pair in layout.branch_pairs:
        if pair == (b, c):
            return values[offset + i * NVEC[c] + k]
        offset += NVEC[pair[0]] * NVEC[pair[1]]
    return 0.0


def brute_q(layout, values, index):
    """The chosen options' values plus the chosen cell of every interacting pair's table, by hand."""
    unary = sum(values[sum(NVEC[:b]) + i] for b, i in enumerate(index))
    pairs = sum(table_cell(layout, values, b, index[b], c, index[c])
                for b in range(len(NVEC)) for c in range(b + 1, len(NVEC)))
    return unary + pairs


@pytest.mark.parametrize("pairs, count", [("none", 0), ("flight", 9), ("all", 10)])
def test_the_pairs_and_the_critics_outputs(pairs, count):
    layout = PairwiseLayout(NVEC, pairs)
    assert len(layout.branch_pairs) == count
    cells = sum(NVEC[b] * NVEC[c] for b, c in layout.branch_pairs)
    assert layout.outputs == critic_outputs(NVEC, pairs) == sum(NVEC) + cells


@pytest.mark.parametrize("pairs", ["none", "flight", "all"])
def test_joint_value_of_a_one_hot_action_is_its_option_values_plus_its_cells(pairs):
    layout = PairwiseLayout(NVEC, pairs)
    torch.manual_seed(0)
    values = torch.randn(layout.outputs, dtype=torch.float64)
    for index in product(*(range(n) for n in NVEC)):
        torch.testing.assert_close(layout.joint_value(values, onehot(index)), brute_q(layout, values, index))


def test_joint_value_of_a_factorised_policy_is_the_expectation_over_every_joint_action():
    layout = PairwiseLayout(NVEC, "all")
    torch.manual_seed(1)
    values = torch.randn(2, layout.outputs, dtype=torch.float64)
    probs = torch.cat([torch.softmax(torch.randn(2, n, dtype=torch.float64), -1) for n in NVEC], -1)
    expected = torch.zeros(2, dtype=torch.float64)
    for index in product(*(range(n) for n in NVEC)):
        chance = torch.stack([probs[:, sum(NVEC[:b]) + i] for b, i in enumerate(index)]).prod(0)
        expected += chance * torch.stack([brute_q(layout, v, index) for v in values])
    torch.testing.assert_close(layout.joint_value(values, probs), expected)
    unary = PairwiseLayout(NVEC, "none").joint_value(values[:, :sum(NVEC)], probs)
    assert not torch.allclose(expected, unary)  # the pairs matter


@pytest.mark.parametrize("pairs", ["flight", "all"])
def test_conditional_option_values_rank_each_branch_with_the_others_fixed(pairs):
    """Within every branch, the conditional values differ from Q(s, a with that branch changed) by one constant."""
    layout = PairwiseLayout(NVEC, pairs)
    torch.manual_seed(2)
    values = torch.randn(layout.outputs, dtype=torch.float64)
    index = (2, 0, 1, 1, 0)
    conditional = layout.conditional_option_values(values, onehot(index))
    for b, n in enumerate(NVEC):
        changed = [list(index[:b]) + [o] + list(index[b + 1:]) for o in range(n)]
        q = torch.stack([torch.as_tensor(brute_q(layout, values, i)) for i in changed])
        gap = q - conditional[sum(NVEC[:b]):sum(NVEC[:b]) + n]
        torch.testing.assert_close(gap, gap[:1].expand(n))
    plain = PairwiseLayout(NVEC, "none")
    torch.testing.assert_close(plain.conditional_option_values(values[:sum(NVEC)], onehot(index)), values[:sum(NVEC)])


def test_bad_pairs_and_outputs_of_the_wrong_size_are_refused():
    with pytest.raises(ValueError, match="critic pairs 'some' is invalid: must be one of"):
        PairwiseLayout(NVEC, "some")
    with pytest.raises(ValueError, match="expected 13"):
        PairwiseLayout(NVEC, "none").split(torch.zeros(14))
