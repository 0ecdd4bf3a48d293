# The quickstart run: `budvln train --config configs/quickstart.yaml`.
# Every key and its default: configs/defaults.yaml (`budvln config defaults`).
run:
  name: quickstart
  seed: 1
  threads: 2
