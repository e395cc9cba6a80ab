"""The paper's scenarios as TOML files, installed as the package ``hybrid.examples``."""
