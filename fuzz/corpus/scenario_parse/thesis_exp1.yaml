# Thesis experiment 1 (Park, Figure 5): two robots, one checkpoint, both survive to tau_1 = 5
# with probability 0.5 (rate log(2)/5).
name: thesis-experiment-1
checkpoints: [5.0]
robots:
  - name: r1
    start: [0.0, 10.0]
    survival: {probability: 0.5, time: 5.0}
  - name: r2
    start: [10.0, 10.0]
    survival: {probability: 0.5, time: 5.0}
destinations:
  - name: d1
    position: [-10.0, 0.0]
    reward: 10.0
  - name: d2
    position: [10.0, 0.0]
    reward: 15.0
