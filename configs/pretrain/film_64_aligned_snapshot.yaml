# Session 10: film_64_dense_snapshot.yaml with the direction targets on the pairs that share a view, not
# merely those with the goal position in view. On v1, 62% of the in-view pairs have the goal camera
# turned more than 90 degrees from the observer's (benchmarks/direction_by_view.py): the goal image then
# shows nothing the observation shows, and no encoder can say where its position lies. Here a pair shares
# a view when the headings also differ by at most 60 degrees; the visible draw and the direction mask use
# it. The two runs differ by that key only; benchmarks/direction_by_view.py compares them on all the val
# pairs with the goal position in view, per relative yaw.
base: film_64_dense_snapshot.yaml
train:
  run_dir: runs/pretrain_film_64_aligned_snapshot
pretrain:
  shared_view_yaw: 60.0
