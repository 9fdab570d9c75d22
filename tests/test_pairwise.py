"""The pairwise critic of the joint action (modules/pairwise.py) against brute force over a tiny action."""

from itertools import product

import pytest
import torch

from rsma_torchrl.modules.pairwise import conditional_option_values, joint_value, split_option_values

NVEC = (3, 2, 4)


def onehot(index):
    return torch.cat([torch.nn.functional.one_hot(torch.tensor(i), n) for i, n in zip(index, NVEC)]).double()


def brute_q(values, index):
    """sum of the chosen options' values plus the dot products of every pair of chosen embeddings, by hand."""
    options, embeddings = split_option_values(values, sum(NVEC))
    entries = [sum(NVEC[:b]) + i for b, i in enumerate(index)]
    pairs = sum(embeddings[j] @ embeddings[k] for a, j in enumerate(entries) for k in entries[a + 1:])
    return options[entries].sum() + pairs


@pytest.mark.parametrize("rank", [0, 1, 3])
def test_joint_value_of_a_one_hot_action_is_the_sum_of_option_values_and_pairwise_products(rank):
    torch.manual_seed(0)
    values = torch.randn(sum(NVEC) * (1 + rank), dtype=torch.float64)
    for index in product(*(range(n) for n in NVEC)):
        torch.testing.assert_close(joint_value(values, onehot(index), NVEC), brute_q(values, index))


def test_joint_value_of_a_factorised_policy_is_the_expectation_over_every_joint_action():
    torch.manual_seed(1)
    values = torch.randn(2, sum(NVEC) * 3, dtype=torch.float64)
    probs = torch.cat([torch.softmax(torch.randn(2, n, dtype=torch.float64), -1) for n in NVEC], -1)
    expected = torch.zeros(2, dtype=torch.float64)
    for index in product(*(range(n) for n in NVEC)):
        chance = torch.stack([probs[:, sum(NVEC[:b]) + i] for b, i in enumerate(index)]).prod(0)
        expected += chance * torch.stack([brute_q(v, index) for v in values])
    torch.testing.assert_close(joint_value(values, probs, NVEC), expected)
    assert not torch.allclose(expected, joint_value(values[:, :sum(NVEC)], probs, NVEC))  # the pairs matter


def test_conditional_option_values_rank_each_branch_with_the_others_fixed():
    """Within every branch, the conditional values differ from Q(s, a with that branch changed) by one constant."""
    torch.manual_seed(2)
    values = torch.randn(sum(NVEC) * 3, dtype=torch.float64)
    index = (2, 0, 1)
    conditional = conditional_option_values(values, onehot(index), NVEC)
    for b, n in enumerate(NVEC):
        changed = [list(index[:b]) + [o] + list(index[b + 1:]) for o in range(n)]
        q = torch.stack([brute_q(values, i) for i in changed])
        gap = q - conditional[sum(NVEC[:b]):sum(NVEC[:b]) + n]
        torch.testing.assert_close(gap, gap[:1].expand(n))
    torch.testing.assert_close(conditional_option_values(values[:sum(NVEC)], onehot(index), NVEC), values[:sum(NVEC)])


def test_critic_outputs_that_are_not_a_multiple_of_the_entries_are_refused():
    with pytest.raises(ValueError, match="multiple of the 9"):
        split_option_values(torch.zeros(10), 9)
