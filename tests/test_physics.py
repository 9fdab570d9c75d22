"""The system model against hand-derived numbers and the paper's invariants."""

import math

import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from rsma_torchrl import ScenarioConfig
from rsma_torchrl.envs.physics import (
    channel_gain,
    elevation_deg,
    fdma_rates,
    los_probability,
    offload_kappa,
    path_loss_db,
    processed_data,
    propulsion_energy,
    propulsion_power,
    sic_rates,
    uplink_rates,
)

CFG = ScenarioConfig()


def test_hover_power_is_blade_plus_induced():
    p = propulsion_power(torch.tensor(0.0), torch.tensor(0.0), CFG)
    assert float(p) == pytest.approx(79.9 + 88.6)


def test_propulsion_power_minimum_near_10_mps():
    v = torch.linspace(0, 30, 3001, dtype=torch.float64)
    p = propulsion_power(v, torch.zeros_like(v), CFG)
    assert 9.5 < float(v[p.argmin()]) < 11.0
    assert float(p.min()) < 168.5


def test_propulsion_energy_by_hand():
    # v_h = 10 m/s, v_v = 2 m/s, t = 5 s, every term of the energy equation by hand
    v, vv, t = 10.0, 2.0, 5.0
    x = v**2 / (2 * 4.03**2)
    power = (79.9 * (1 + 3 * v**2 / 120**2) + 0.5 * 0.6 * 1.225 * 0.05 * 0.503 * v**3
             + 88.6 * math.sqrt(math.sqrt(1 + x**2) - x) + 11.46 * vv)
    e = propulsion_energy(torch.tensor(v), torch.tensor(vv), torch.tensor(t), CFG)
    assert float(e) == pytest.approx(t * power, rel=1e-6)


def test_propulsion_is_finite_at_high_speed():
    v = torch.tensor([0.0, 1e3, 1e5])
    assert torch.isfinite(propulsion_power(v, v, CFG)).all()


def test_path_loss_at_45_degrees():
    h, dist = torch.tensor(100.0), torch.tensor(100.0)
    assert float(elevation_deg(h, dist)) == pytest.approx(45.0)
    p_los = 1 / (1 + 12.08 * math.exp(-0.11 * (45 - 12.08)))
    assert float(los_probability(torch.tensor(45.0), 12.08, 0.11)) == pytest.approx(p_los, rel=1e-6)
    a2 = 20 * math.log10(4 * math.pi * 2.4e9 / 3e8) + 23
    expected = 20 * math.log10(math.sqrt(2) * 100) + (1.6 - 23) * p_los + a2
    assert expected == pytest.approx(89.88, abs=0.01)
    assert float(path_loss_db(h, dist, CFG)) == pytest.approx(expected, abs=1e-4)


def test_gain_directly_above_uses_90_degrees():
    gain = channel_gain(torch.tensor([500.0, 500.0, 200.0]), torch.tensor([[500.0, 500.0]]), CFG)
    p_los = 1 / (1 + 12.08 * math.exp(-0.11 * (90 - 12.08)))
    pl = 20 * math.log10(200) + (1.6 - 23) * p_los + 20 * math.log10(4 * math.pi * 2.4e9 / 3e8) + 23
    assert float(gain[0]) == pytest.approx(10 ** (-pl / 10), rel=1e-5)


def test_two_message_sic_by_hand():
    b = 1e6
    snr = torch.tensor([3.0, 1.0])
    first = sic_rates(snr, torch.tensor([0, 1]), b)
    assert first.tolist() == pytest.approx([b * math.log2(1 + 3 / 2), b * math.log2(2)])
    second = sic_rates(snr, torch.tensor([1, 0]), b)
    assert second.tolist() == pytest.approx([b * math.log2(4), b * math.log2(1 + 1 / 4)])
    assert float(first.sum()) == pytest.approx(b * math.log2(5))
    assert float(second.sum()) == pytest.approx(b * math.log2(5))


def test_two_gt_rsma_priority_by_hand():
    cfg = ScenarioConfig(num_gts=2)
    gain = torch.tensor([2e-9, 1e-9], dtype=torch.float64)
    fractions = torch.tensor([[0.5, 0.25], [0.25, 0.75]], dtype=torch.float64)
    rates = uplink_rates(gain, torch.tensor([True, True]), fractions, cfg)
    n = cfg.noise_power_w
    q = [2e-9 * 0.5 * 5e-3, 2e-9 * 0.25 * 5e-3, 1e-9 * 0.25 * 5e-3, 1e-9 * 0.75 * 5e-3]
    # equal mu: GT 0 (higher gain) first, its two sub-messages back to back, then GT 1
    r = [1e6 * math.log2(1 + q[j] / (n + sum(q[j + 1:]))) for j in range(4)]
    assert rates.tolist() == pytest.approx([r[0] + r[1], r[2] + r[3]], rel=1e-7)


@pytest.mark.parametrize("seed", range(5))
def test_sum_rate_does_not_depend_on_order(seed):
    g = torch.Generator().manual_seed(seed)
    snr = torch.rand(32, 6, generator=g, dtype=torch.float64) * 1e3
    total = 1e6 * torch.log2(1 + snr.sum(-1))
    for _ in range(5):
        order = torch.rand(32, 6, generator=g).argsort(-1)
        assert torch.allclose(sic_rates(snr, order, 1e6).sum(-1), total, rtol=1e-10)


def test_equal_mu_rsma_priority_equals_noma_of_total_power():
    g = torch.Generator().manual_seed(0)
    gain = torch.rand(64, 3, generator=g, dtype=torch.float64) * 1e-9
    offload = torch.rand(64, 3, generator=g) < 0.7
    fractions = torch.rand(64, 3, 2, generator=g, dtype=torch.float64) / 2
    rsma = uplink_rates(gain, offload, fractions, ScenarioConfig(access="rsma"))
    noma = uplink_rates(gain, offload, fractions, ScenarioConfig(access="noma"))
    assert torch.allclose(rsma, noma, rtol=1e-9)


def test_asymmetric_mu_can_differ_from_noma():
    cfg = ScenarioConfig(split_ratios=(0.2, 0.8), r_min=4.0)
    gain = torch.tensor([[1.0e-9, 0.9e-9, 0.1e-9]], dtype=torch.float64)
    fractions = torch.full((1, 3, 2), 0.5, dtype=torch.float64)
    offload = torch.ones(1, 3, dtype=torch.bool)
    rsma = uplink_rates(gain, offload, fractions, cfg)
    noma = uplink_rates(gain, offload, fractions, cfg.replace(access="noma"))
    assert not torch.allclose(rsma, noma)
    assert float(rsma.sum()) == pytest.approx(float(noma.sum()), rel=1e-9)


def test_fdma_has_no_interference():
    gain = torch.tensor([1e-9, 2e-9, 3e-9])
    alone = fdma_rates(gain, torch.tensor([5e-3, 0.0, 0.0]), CFG)
    together = fdma_rates(gain, torch.tensor([5e-3, 5e-3, 5e-3]), CFG)
    assert float(alone[0]) == pytest.approx(float(together[0]))
    share = 1e6 / 3
    assert float(alone[0]) == pytest.approx(share * math.log2(1 + 1e-9 * 5e-3 / (CFG.noise_power_w / 3)), rel=1e-5)


@pytest.mark.parametrize("access", ["rsma", "noma", "fdma"])
@pytest.mark.parametrize("decoding", ["priority", "random", "gain"])
def test_rates_nonnegative_and_zero_power_gives_zero(access, decoding):
    cfg = ScenarioConfig(access=access, decoding=decoding)
    g = torch.Generator().manual_seed(1)
    gain = torch.rand(16, 3, generator=g) * 1e-8
    fractions = torch.rand(16, 3, 2, generator=g) / 2
    fractions[:, 1] = 0.0
    offload = torch.ones(16, 3, dtype=torch.bool)
    offload[:, 2] = False
    rates = uplink_rates(gain, offload, fractions, cfg, generator=g)
    assert (rates >= 0).all() and torch.isfinite(rates).all()
    assert (rates[:, 1] == 0).all() and (rates[:, 2] == 0).all()
    assert (rates[:, 0] > 0).all()


def test_computing_model_by_hand():
    r, c, d, t = torch.tensor([1000.0]), torch.tensor([1000.0]), torch.tensor([1200.0]), torch.tensor([2.0])
    kappa = offload_kappa(r, c, d, 300.0)
    assert float(kappa) == pytest.approx(300 * 1200 / (1000 * 1000 + 300 * 1200))
    offloaded = processed_data(torch.tensor([True]), r, c, d, t, 300.0, 5.0)
    assert float(offloaded) == pytest.approx(float(kappa) * 2 * 1000)
    local = processed_data(torch.tensor([False]), r, c, d, t, 300.0, 5.0)
    assert float(local) == pytest.approx(2 * 5.0)
    zero = processed_data(torch.tensor([True]), torch.tensor([0.0]), c, d, t, 300.0, 5.0)
    assert float(zero) == 0.0


def test_optimal_order_is_never_worse_on_processed_data():
    from rsma_torchrl.envs.physics.multiple_access import all_orders

    cfg = ScenarioConfig(decoding="optimal", split_ratios=(0.3, 0.7))
    g = torch.Generator().manual_seed(3)
    n = 128
    gain = torch.rand(n, 3, generator=g) * 1e-9 + 1e-11
    fractions = torch.rand(n, 3, 2, generator=g) / 2
    offload = torch.rand(n, 3, generator=g) < 0.8
    cycles = 500 + 2000 * torch.rand(n, 3, generator=g)
    data = 1000 + 500 * torch.rand(n, 3, generator=g)
    t = torch.ones(n, 1) * 2

    def processed(c):
        rates = uplink_rates(gain, offload, fractions, c, generator=g, permutations=all_orders(6),
                             optimal_inputs=(offload, cycles, data, t))
        return processed_data(offload, rates / 1e3, cycles, data, t, c.f_uav, c.f_gt).sum(-1)

    best = processed(cfg)
    for other in ("priority", "gain", "random"):
        assert (best >= processed(cfg.replace(decoding=other)) * (1 - 1e-5)).all()


@settings(max_examples=60, deadline=None)
@given(
    snr=st.lists(st.floats(0.0, 1e6, allow_nan=False), min_size=1, max_size=8),
    seed=st.integers(0, 2**31 - 1),
)
def test_sic_sum_rate_is_order_free_and_rates_nonnegative(snr, seed):
    values = torch.tensor(snr, dtype=torch.float64)
    order = torch.randperm(len(snr), generator=torch.Generator().manual_seed(seed))
    rates = sic_rates(values, order, 1e6)
    assert (rates >= 0).all() and torch.isfinite(rates).all()
    assert float(rates.sum()) == pytest.approx(1e6 * math.log2(1 + sum(snr)), rel=1e-9, abs=1e-6)
