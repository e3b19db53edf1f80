"""Optimisation studies with the simulator in the loop (every evaluation a cached, resumable sweep case)."""
