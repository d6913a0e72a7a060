base: test_case_2
description: "PAL Talos, test case 2 at the paper's magnitude: stepping in place while the hands are pulled up by 200 N each, then pushed down by 200 N each"
robot: {name: talos}
plan: {hand_force_scale: 1.6667}
