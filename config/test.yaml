# The configuration the test suite runs (the miniature press).
scene: scenes/tiny.yaml
