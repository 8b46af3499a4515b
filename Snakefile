# rhodsph study: drop coalescence and break-up through the energy balance of RHOD-SPH.
#
#   snakemake -j2 figures                                  # the default study (config/config.yaml)
#   snakemake -j2 figures --configfile config/smoke.yaml   # minutes: CI and first contact
#   snakemake -j2 convergence --configfile config/convergence.yaml   # the W_sigma gap to N = 160
#   snakemake figures --profile profiles/slurm --configfile config/paper.yaml   # on a cluster
#
# Name the target before --configfile (or write --configfile=FILE): --configfile takes several
# files, so in `--configfile config/smoke.yaml figures` Snakemake reads `figures` as a config
# file. `figures` is also the default target.
#
# run (one job per case, variant and N: builds case.nc, writes run.nc) -> surface (level set of the snapshots)
#      -> energy (one dataset per case and variant, all N along a dimension N) -> figures
from snakemake.utils import min_version

min_version("8.0")


configfile: "config/config.yaml"


include: "workflow/rules/common.smk"  # validates the config before anything else
include: "workflow/rules/cases.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/surface.smk"
include: "workflow/rules/energy.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/validation.smk"


localrules:  # aggregation and plots run on the submitting host
    figures,
    convergence,
    ablation,
    ablation_table,
    runs,
    surfaces,
    energies,
    energy,
    stability,
    figure,
    validation_errors,
    movie,


rule figures:
    """Every figure of the study (the default target)."""
    default_target: True
    input:
        [figure_files(name) for name in STUDY_FIGURES],
        movie_files(),


rule validation:
    """The validation study: analytic references at every configured N and scheme, and the
    speed-accuracy figure drawn from them (snakemake -j2 validation --configfile config/validation.yaml)."""
    input:
        validation_files(),
        figure_files("speed-accuracy"),


rule ablation:
    """The CSF ablation: both scenes with each correction off in turn and with bare Eq. 4, a
    figure and a markdown table (snakemake -j2 ablation --configfile config/ablation.yaml)."""
    input:
        figure_files("ablation"),
        out("ablation.md"),


rule convergence:
    """The convergence figure of the W_sigma gap over every configured N (its energy datasets;
    snakemake -j2 convergence --configfile config/convergence.yaml)."""
    input:
        figure_files("convergence"),


rule stability_map:
    """The stability map alone: every stability case's short runs, their datasets and the figure
    (snakemake -j2 stability_map --configfile config/config.yaml config/stability.yaml)."""
    input:
        figure_files("stability"),


rule movies:
    """One animation (GIF) per paper-scene run at the highest N of its case."""
    input:
        movie_files(),


rule runs:
    """Every production run."""
    input:
        run_files("run.nc"),


rule surfaces:
    """The level-set surface of every production run."""
    input:
        run_files("surface.nc"),


rule energies:
    """The energy dataset of every case and variant."""
    input:
        energy_files(),


onsuccess:
    report_unstable_runs()


onerror:
    report_unstable_runs()
