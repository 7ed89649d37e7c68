"""Landmark orders and the maps between MANO, OpenPose and Aria."""

from __future__ import annotations

from aria2mano.hand import landmarks as lm


def test_orders_have_21_unique_names() -> None:
    for names in (lm.MANO16_TIPS_NAMES, lm.OPENPOSE21_NAMES, lm.ARIA21_NAMES):
        assert len(names) == 21
        assert len(set(names)) == 21


def test_openpose_from_mano_is_a_permutation_by_name() -> None:
    assert sorted(lm.OPENPOSE_FROM_MANO16_TIPS) == list(range(21))
    mano_as_openpose = {
        "wrist": "wrist",
        "thumb1": "thumb_cmc",
        "thumb2": "thumb_mcp",
        "thumb3": "thumb_ip",
        **{
            f"{f}{i}": f"{f}_{j}"
            for f in ("index", "middle", "ring", "pinky")
            for i, j in zip((1, 2, 3), ("mcp", "pip", "dip"), strict=True)
        },
        **{t: t for t in lm.TIP_NAMES},
    }
    for op_row, mano_row in enumerate(lm.OPENPOSE_FROM_MANO16_TIPS):
        assert mano_as_openpose[lm.MANO16_TIPS_NAMES[mano_row]] == lm.OPENPOSE21_NAMES[op_row]


def test_aria_maps_agree_with_each_other_and_by_name() -> None:
    assert len(lm.MANO16_TIPS_FROM_ARIA) == 20  # palm centre has no partner
    assert lm.OPENPOSE_FROM_ARIA == (4, 8, 12, 16, 20, 0, 2, 3, 5, 6, 7, 9, 10, 11, 13, 14, 15, 17, 18, 19)
    aria_words = {"proximal": "mcp", "intermediate": "pip", "distal": "dip"}
    thumb_words = {"intermediate": "mcp", "distal": "ip"}  # Aria's thumb skips the CMC
    for aria_row, op_row in enumerate(lm.OPENPOSE_FROM_ARIA):
        finger, _, part = lm.ARIA21_NAMES[aria_row].partition("_")
        if part == "tip" or finger == "wrist":
            expected = lm.ARIA21_NAMES[aria_row]
        else:
            words = thumb_words if finger == "thumb" else aria_words
            expected = f"{finger}_{words[part]}"
        assert lm.OPENPOSE21_NAMES[op_row] == expected
    assert 1 not in lm.OPENPOSE_FROM_ARIA  # OpenPose thumb CMC is never observed by Aria


def test_finger_joints_follow_the_tree() -> None:
    for joints in lm.FINGER_JOINTS.values():
        assert lm.MANO_PARENTS[joints[0]] == 0
        assert lm.MANO_PARENTS[joints[1]] == joints[0]
        assert lm.MANO_PARENTS[joints[2]] == joints[1]
