"""Learning from the exact optimum: the DP's optimal episodes over many layouts as demonstrations, behaviour cloning
and DAgger with the DP as the expert, and the demonstrations as a Minari dataset."""
