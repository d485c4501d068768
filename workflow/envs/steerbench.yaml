# Software for every rule when run with `snakemake --sdm conda`: Python 3.11 and
# this repository's package (with its pinned dependencies) installed from the
# working copy.  The default run uses the package already installed.
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -e ../..
