"""Parameters: schema, YAML loading with precise errors, and the rules a buildable hand obeys."""

from rimcad.params.load import dump_hand, load_hand, parse_hand
from rimcad.params.schema import FINGER_JOINTS, FINGERS, HandSpec

DEFAULT_PARAMS = "params/rim_hand.yaml"

__all__ = ["DEFAULT_PARAMS", "dump_hand", "FINGERS", "FINGER_JOINTS", "HandSpec", "load_hand", "parse_hand"]
