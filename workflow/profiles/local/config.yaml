# A laptop or workstation: `snakemake --profile workflow/profiles/local`.
cores: 2
printshellcmds: true
rerun-incomplete: true
keep-incomplete: true   # a killed expert keeps its partial eval.csv; the rerun resumes from state.pkl
keep-going: true
