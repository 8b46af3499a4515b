# figures: drawn by rhodsph.figures.draw (the same function as `rhodsph figure NAME INPUT... -o`).
#   fig2            coalescence energy balance (paper Fig. 2)
#   fig4            oscillating drop: energies, break-up / reconnection, particle snapshots (Figs. 3-4)
#   convergence     the W_sigma gap against N at chosen instants and at the end, observed order
#   speed-accuracy  energy-closure error and gap error against wall time, one point per N and scheme
#   stability       scheme x N x c0 x cfl: stable / unstable and why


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
