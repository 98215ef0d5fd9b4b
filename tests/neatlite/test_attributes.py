"""Gene attribute settings: read from the section they belong to, once, with no global cache."""

import dataclasses
import pickle

from neatlite import attributes
from neatlite.attributes import attribute_params
from neatlite.config import GenomeSection


def test_attribute_settings_live_on_the_section_not_in_a_module_cache():
    gc = GenomeSection(weight_mutate_power=0.25, bias_init_type="uniform", bias_max_value=3.0)
    weight = attribute_params(gc, "weight")
    assert weight is gc.float_attributes["weight"]  # read once per section
    assert (weight.power, weight.mutate_rate, weight.low, weight.high) == (0.25, 0.8, -30.0, 30.0)
    assert attribute_params(gc, "bias").uniform and attribute_params(gc, "bias").high == 3.0
    changed = dataclasses.replace(gc, weight_mutate_power=0.5)
    assert attribute_params(changed, "weight").power == 0.5  # a new section, new settings
    assert attribute_params(gc, "weight").power == 0.25
    assert changed != gc and dataclasses.replace(changed, weight_mutate_power=0.25) == gc
    assert pickle.loads(pickle.dumps(gc)) == gc  # process pools still get the section
    module_state = [
        name for name, value in vars(attributes).items()
        if isinstance(value, dict) and not name.startswith("__")
    ]  # fmt: skip
    assert module_state == []
