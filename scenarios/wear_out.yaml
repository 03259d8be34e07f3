# Wear-out: failure rates that change over time (docs/model.md, "Failure rates over time").
# Thesis experiment 3's robots and destinations with three checkpoints, but r1 crosses rough
# ground until t = 2 and drives on road after it, while r2's battery wears: it is likelier to
# fail the longer the mission runs. Each rate is a piecewise-constant schedule in absolute time
# (`until` ends a piece; the last piece runs to the end of the mission).
name: wear-out
checkpoints: [2.0, 4.0, 6.0]
robots:
  - name: r1
    start: [0.0, 10.0]
    failure_rate: [{until: 2.0, rate: 0.25}, {rate: 0.02}]
  - name: r2
    start: [10.0, 10.0]
    failure_rate: [{until: 3.0, rate: 0.01}, {until: 5.0, rate: 0.1}, {rate: 0.3}]
destinations:
  - name: d1
    position: [-10.0, 0.0]
    reward: 10.0
  - name: d2
    position: [10.0, 0.0]
    reward: 15.0
