run:
  # Name of the run: its directory is <root>/<name>
  name: quickstart
  # Directory that holds run directories
  root: runs
  # Master seed; every random stream derives from it
  seed: 1
  # CPU threads the whole process may use (learner and actors together)
  threads: 2
  # Terminal log level
  log_level: info
