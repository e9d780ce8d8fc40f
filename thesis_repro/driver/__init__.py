"""The driver behind `run_experiments.py`, the layer above the experiments:

  options   the command line (`parse_args`) and the default folders
  runs      one run: the plan checked before any work, then each experiment's run
  sweeps    `--seeds`: a run per seed and the summary over them
"""
