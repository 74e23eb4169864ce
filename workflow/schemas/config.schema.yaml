$schema: "https://json-schema.org/draft/2020-12/schema"
description: rollcomp workflow configuration (the scene itself is validated by pipeline/scene/)
type: object
properties:
  scene:
    type: string
    description: path of the scene YAML file
    pattern: "\\.ya?ml$"
  fem_ranks:
    type: integer
    minimum: 1
    default: 1
    description: MPI ranks of the FEM rule (mpiexec -n)
  conveyor_scene:
    type: string
    description: scene of the chapter-2 conveyor sweep (conveyor_quick / conveyor_full targets)
    pattern: "\\.ya?ml$"
  study_quick:
    type: integer
    minimum: 0
    maximum: 1
    default: 0
    description: 1 = two rungs per ladder in the accuracy_cost targets (rollcomp study accuracy-cost --quick)
required: [scene]
additionalProperties: false
