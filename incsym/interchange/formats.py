"""The spec file formats incsym reads and writes, and gr1c's initial conditions."""

# the one list of each (the CLI's choices come from here)
FORMATS = ("yaml", "gr1c", "slugsin", "structuredslugs")
EXPORT_FORMATS = ("slugsin", "gr1c")
EXTENSIONS = {".yaml": "yaml", ".yml": "yaml", ".spc": "gr1c", ".slugsin": "slugsin",
              ".structuredslugs": "structuredslugs"}
GR1C_INITS = ("ALL_ENV_EXIST_SYS_INIT", "ALL_INIT")
