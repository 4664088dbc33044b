"""Model files (TOML) and the built-in Skoda 109E model: :func:`load_model`, :func:`builtin_model`."""

from .load import (
    builtin_model,
    builtin_text,
    dump_builtin,
    load_model,
    model_from_data,
    model_from_toml,
    parse_toml,
    text_hash,
)

__all__ = [
    "builtin_model",
    "builtin_text",
    "dump_builtin",
    "load_model",
    "model_from_data",
    "model_from_toml",
    "parse_toml",
    "text_hash",
]
