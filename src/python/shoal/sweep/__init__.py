"""shoal.sweep, the command shoal-sweep (`python -m shoal.sweep`): studies (parameter sweeps) of
shoal runs, on this machine's cores or on a Slurm cluster as job arrays. See `shoal-sweep --help`
and the README."""
