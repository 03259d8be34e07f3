# Random sample 2 for plan_values_test (n = 2, k = 3, early finishes possible).
name: sample-02
time_cost: 1.434
checkpoints: [3.073, 6.088, 9.816]
robots:
  - {name: r1, start: [-6.61, 12.69], speed: 1.73, survival: {probability: 0.577, time: 9.816}}
  - {name: r2, start: [4.14, 7.06], speed: 0.67, survival: {probability: 0.545, time: 9.816}}
destinations:
  - {name: d1, position: [-4.24, 5.3], reward: 9.95}
  - {name: d2, position: [-7.07, 4.98], reward: 18.03}
