# Gibson ImageNav training on Habitat, the paper's setup (Sec. IV; reference §4.3, §5): the full RFSG
# model, 128 x 128 RGB, HFOV 90, camera 1.25 m, FORWARD 0.25 m, turns of 30 degrees, success within
# 1.0 m (geodesic) after STOP, 1000 steps per training episode, sliding along walls ON (habitat's
# default, which the official runs used; it changes SR by many points, so it is stated here).
# 72 training scenes, ZER episodes in train/train.json.gz + train/content/. See docs/habitat.md.
base: ../rfsg.yaml
env:
  backend: habitat
  split: train
  resolution: 128
  hfov: 90.0
  num_actions: 5              # STOP, FORWARD, LEFT, RIGHT, BACKWARD as in the paper; official.yaml: 4
  forward_step: 0.25
  turn_angle: 30.0
  success_distance: 1.0
  max_steps: 1000
  reward: distance_to_view
  camera_height: 1.25
  habitat:
    task_config: benchmark/nav/imagenav/imagenav_gibson.yaml
    dataset_type: PointNav-v1
    data_path: data/datasets/imagenav/gibson/v1/{split}/{split}.json.gz
    scenes_dir: data/scene_datasets
    split_names: {test: val}  # the Mezghani test episodes ship as val/val.json.gz
    agent_height: 1.5
    agent_radius: 0.1
    allow_sliding: true
    goal_yaw: stable
# Gibson has no object annotations: detections come from a COCO YOLO (the official code uses
# YOLOv5s-seg). Put the weights there, see docs/habitat.md.
detector:
  kind: yolo
  weights: data/weights/yolov5su.pt
  conf_threshold: 0.25
  iou_threshold: 0.45
train:
  num_envs: 10                # per GPU worker; the paper's comparison runs train for 500M steps
  total_frames: 500000000
