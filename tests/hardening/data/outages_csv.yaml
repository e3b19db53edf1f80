# Mutation-suite input (tests/hardening/mutation.py): a timetable CSV on the bundled Direttissima with two
# substation outages, so that the outages: list and the CSV form are mutated like the bundled files.
name: outages_csv
topology: direttissima
dt_s: 1.0
vehicles:
  etr1000: {file: etr1000, supply_system: 3kV_DC}
outages:
  - {substation: SSE05}
  - {substation: SSE11, from_s: "07:30", to_s: "08:15"}
timetable:
  csv: services.csv
