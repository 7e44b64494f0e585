"""hsgm.datasets: VLN-CE episode files (R2R-CE, RxR-CE, ObjectNav), generators, built-in splits.

- `formats`: `load_dataset` / `save_dataset` (+ `_gt` files), `check_file` for validation.
- `dataset`: `Dataset`, `GroundTruth`, `ObjectGoal`, `ViewPoint` (internal z-up frame).
- `splits`: built-in named splits (`synth-r2r/val_unseen`, ...), `load_named(name_or_path)`.
- `generate` / `objectnav_gen`: episodes on our scenes; `gt`: the ground-truth follower.
- `route` / `instructions` / `phrases`: route reading and R2R / RxR-style wording.
- `stats`: what `hsgm dataset stats` prints.
"""
