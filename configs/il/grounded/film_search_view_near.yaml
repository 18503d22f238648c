# Session 12: film_search_view.yaml with the view rule's blind spot closed. Near the goal its position is
# beside or behind the camera, so "position in view and heading within 60 deg" kept the searching expert
# exploring where the frame already shows the goal image (922 of 1,003 such val steps of the view-rule
# agent), and that agent learned to walk away: 46 of 100 val episodes within 1 m, 17 stopped there.
# env.search_seen_within=1.0 counts the goal as seen within the success distance at a heading within 60 deg.
base: film_search_view.yaml
env:
  search_seen_within: 1.0
train:
  run_dir: runs/grounded/film_search_view_near
