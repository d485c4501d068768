# A laptop or workstation: `snakemake --profile workflow/profiles/local`.
cores: 2
printshellcmds: true
rerun-incomplete: true
keep-going: true
