# Shared helpers: the scene lists implied by the config, checked before any job runs.
from chuteflow.config import check, groups, calibration_group, code_version, scene_group
from chuteflow.scene import GROUP_PATTERN, PACKING_PATTERN, SCENE_PATTERN, Scene
from chuteflow.simulate import scene_params

check(config)

GROUPS = groups(config)                      # scene group -> scenes (one per seed)
GROUP_IDS = sorted(GROUPS)
VERTICAL_FREE = sorted(g for g, sc in GROUPS.items()
                       if sc[0].tilt_deg == 0 and sc[0].variant == "free")
TILT_GROUPS = sorted((g for g, sc in GROUPS.items()
                      if sc[0].width == config["scenes"]["tilt_width"] and sc[0].variant == "free"),
                     key=lambda g: GROUPS[g][0].tilt_deg)
CALIBRATION = calibration_group(config)


def params_of(*sections):
    """Only the rule's own config sections, as plain values (predictable reruns)."""
    return {s: config[s] for s in sections}


wildcard_constraints:
    scene=SCENE_PATTERN,
    group=GROUP_PATTERN,
    packing=PACKING_PATTERN,
