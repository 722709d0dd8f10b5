seed: 2
duration: 1
sensor: {model: mid360, position: [0, 0, 0.3], return_mode: strongest}
target: {model: tello, reflectivity: 0.2}
trajectory: {type: csv, file: flight.csv, offset: [0, 0, 1]}
distractors:
  - {model: person, trajectory: {type: line, from: [2, 2, 0], to: [3, 2, 0], speed: 0.5}}
