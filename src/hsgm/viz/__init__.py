"""hsgm.viz: HTML run reports, top-down trajectory maps, episode videos and rerun logs."""
