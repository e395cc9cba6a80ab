"""The paper's scenarios as TOML files, installed as the package ``analysis.examples``."""
