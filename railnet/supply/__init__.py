"""Supply adequacy: a finished run checked against the ratings and protection of its line (docs/supply.md).

Post-run evaluation of what a run records (the substations table, the trains table, the network topology); the
engine is not changed. One module per concern: :mod:`duty` (duty classes), :mod:`series` (fixed-step series and
windows), :mod:`substations` (rating use, thermal state, peaks, grid-side energy, metering), :mod:`voltage`
(EN 50163 durations), :mod:`nodal` (the network's nodal matrices read from railnet.power.network),
:mod:`conductors` (contact-line RMS against ratings), :mod:`protection` (DC short-circuit discrimination),
:mod:`adequacy` (all of them as the summary's keys).
"""
