# the wildcards of every rule. A production run's case (particles, scene constants, run options) is
# built by its run job, which writes it to case.nc beside run.nc (simulate.smk, rule run).


wildcard_constraints:
    case="|".join(re.escape(c) for c in config["cases"]),
    variant="|".join(re.escape(v) for v in config["variants"]),
    scheme="|".join(re.escape(s) for s in SCHEMES),
    N=r"\d+",
    c0=r"[0-9.e+-]+",
    cfl=r"[0-9.e+-]+",
