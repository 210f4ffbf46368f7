# buf lint configuration for the wire contract: buf's DEFAULT rule set (named STANDARD since buf config v2), nothing
# excluded. The one comment ignore (SERVICE_SUFFIX on avs.v1.RobotLink) keeps the
# service name DESIGN.md §4 fixes.
version: v2
lint:
  use:
    - STANDARD
breaking:
  use:
    - FILE
