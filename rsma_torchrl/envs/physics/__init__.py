"""The system model of the paper as pure, batched tensor functions (section II)."""

from rsma_torchrl.envs.physics.channel import channel_gain, elevation_deg, los_probability, path_loss_db
from rsma_torchrl.envs.physics.computing import offload_kappa, processed_data
from rsma_torchrl.envs.physics.multiple_access import (
    all_orders,
    decoding_order,
    fdma_rates,
    gain_order,
    message_powers,
    message_snr,
    optimal_order,
    priority_order,
    priority_weights,
    random_order,
    sic_rates,
    uplink_rates,
)
from rsma_torchrl.envs.physics.propulsion import propulsion_energy, propulsion_power

__all__ = [
    "all_orders",
    "channel_gain",
    "decoding_order",
    "elevation_deg",
    "fdma_rates",
    "gain_order",
    "los_probability",
    "message_powers",
    "message_snr",
    "offload_kappa",
    "optimal_order",
    "priority_weights",
    "path_loss_db",
    "priority_order",
    "processed_data",
    "propulsion_energy",
    "propulsion_power",
    "random_order",
    "sic_rates",
    "uplink_rates",
]
