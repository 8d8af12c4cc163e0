"""shoal.fit: shoal-fit, the robot model fitted to a lab's tracked runs (tracks and fin
commands), in shoal's own physics (shoal.sim.Replay).

  cli       the command line (build/bin/shoal-fit, `python -m shoal.fit`)
  data      the tracks and fins files, read and checked
  segments  the tracks cut into segments; noise estimated from the data
  solve     the least-squares fit, its intervals and which parameters the data determine
  report    profile.yaml, fit.json, report.md
  params    the parameters by override path: the default set and those --fit accepts
  synthetic tracks and fins from a perturbed model, to check the fit against ground truth
"""
