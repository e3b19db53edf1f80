"""Figures of merit computed from a run's tables (numbers, not drawings): energy net of storage and per
substation, EN 50388 supply quality. The engine's result assembly and the report both use them."""
