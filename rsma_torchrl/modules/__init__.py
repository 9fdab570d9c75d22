"""The diffusion actor, MLP networks, the factorised action distribution and the closed-form Mish."""
