# Software of every rule (used with --software-deployment-method conda; the default run uses the
# environment snakemake was started from, where rhodsph is installed with `pip install -e .`).
channels:
  - conda-forge
dependencies:
  - python>=3.11
  - numpy>=1.26
  - numba>=0.59
  - xarray>=2024.1
  - netcdf4>=1.6
  - scikit-image>=0.22
  - matplotlib>=3.8
  - tqdm>=4.66
  - pip
  - pip:
      - -e ../..   # rhodsph itself, from the repository root
