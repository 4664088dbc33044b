"""Options shared by the commands: model file and operating point (units converted here, at the edge)."""

from __future__ import annotations

import argparse
import dataclasses

from ..drive.model import DriveModel, OperatingPoint
from ..errors import ModelError
from ..modelfile import load_model
from ..units import to_si


def add_model_options(parser: argparse.ArgumentParser) -> None:
    """``--model PATH``."""
    parser.add_argument("--model", metavar="PATH", help="model file (TOML); default: the built-in Skoda 109E")


def add_operating_options(parser: argparse.ArgumentParser) -> None:
    """``--s0``, ``--speed`` [km/h], ``--wheel-load`` [N]; defaults from the model file."""
    parser.add_argument("--s0", metavar="S0", help="longitudinal creepage s0 [-] (default: model's)")
    parser.add_argument("--speed", metavar="KMH", help="vehicle speed [km/h], or with a unit ('55 m/s')")
    parser.add_argument(
        "--wheel-load", metavar="N", help="vertical wheel load N0 [N], or with a unit ('100 kN')"
    )


def _quantity(text: str, dimension: str, default_unit: str, option: str) -> float:
    text = text.strip()
    try:
        float(text)
    except ValueError:
        return to_si(text, dimension, option)
    return to_si(f"{text} {default_unit}" if default_unit else text, dimension, option)


def load(args: argparse.Namespace) -> DriveModel:
    """The model named by ``--model`` (or the built-in one)."""
    return load_model(args.model)


def operating_point(args: argparse.Namespace, model: DriveModel, s0: str | None = None) -> OperatingPoint:
    """The model's operating point with the options given on the command line applied."""
    point = model.operating_point
    changes = {}
    s0 = args.s0 if s0 is None else s0
    if s0 is not None:
        changes["creepage"] = _quantity(s0, "dimensionless", "", "--s0")
    if args.speed is not None:
        changes["speed"] = _quantity(args.speed, "speed", "km/h", "--speed")
    if args.wheel_load is not None:
        changes["wheel_load"] = _quantity(args.wheel_load, "force", "N", "--wheel-load")
    point = dataclasses.replace(point, **changes)
    if not point.speed > 0:
        raise ModelError("--speed", point.speed * 3.6, "a speed > 0 km/h")
    if not point.wheel_load > 0:
        raise ModelError("--wheel-load", point.wheel_load, "a wheel load > 0 N")
    if not -1 < point.creepage < 1:
        raise ModelError("--s0", point.creepage, "a creepage with |s0| < 1")
    return point
