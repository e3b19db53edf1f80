"""Optimisers with the simulator in the loop: storage placement and sizing (railnet.optimise.storage)."""
