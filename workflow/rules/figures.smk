# figures: drawn by rhodsph.figures.draw (the same function as `rhodsph figure NAME INPUT... -o`).
#   fig1            coalescence, early stages: particles coloured by |u| (paper Fig. 1)
#   fig2            coalescence energy balance (paper Fig. 2)
#   fig4            oscillating drop: energies, break-up / reconnection, particle snapshots (Figs. 3-4)
#   convergence     the W_sigma gap against N at chosen instants and at the end, observed order
#   speed-accuracy  error against cost per scheme: the validation references (validation.smk),
#                   the paper scenes' energy closure and their gap where it is zero in theory
#   stability       scheme x N x c0 x cfl: stable / unstable and why
# movie: the animation of one run (rhodsph.movie, as `rhodsph movie run.nc -o run.gif`)


rule figure:
    """One figure, in every configured format."""
    input:
        figure_inputs,
    output:
        expand(out("figures", "{{name}}.{ext}"), ext=figure_formats()),
    params:
        name=lambda w: w.name,
        options=figure_options,
        version=figures_version(),
    wildcard_constraints:
        name="|".join(re.escape(n) for n in FIGURES),
    log:
        out("figures", "logs", "{name}.log"),
    benchmark:
        out("figures", "benchmarks", "{name}.tsv")
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        "../envs/rhodsph.yaml"
    script:
        "../scripts/figure.py"


rule movie:
    """The animation of one run: particles coloured by pressure beside the energy curves (GIF)."""
    input:
        out(RUN, "run.nc"),
    output:
        out(RUN, "movie.gif"),
    params:
        colour="pressure",
        version=movie_version(),
    log:
        out(RUN, "logs", "movie.log"),
    benchmark:
        out(RUN, "benchmarks", "movie.tsv")
    threads: 1
    resources:
        mem_mb=lambda w: int(1000 + n_particles(w.case, w.N) * 2e-3),
        runtime=15,
    conda:
        "../envs/rhodsph.yaml"
    script:
        "../scripts/movie.py"


rule ablation_table:
    """The CSF ablation table as markdown (rhodsph.ablation.markdown), for docs/reproduction.md."""
    input:
        ablation_inputs(),
    output:
        out("ablation.md"),
    params:
        version=figures_version(),
    log:
        out("logs", "ablation_table.log"),
    benchmark:
        out("benchmarks", "ablation_table.tsv")
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        "../envs/rhodsph.yaml"
    script:
        "../scripts/ablation_table.py"
