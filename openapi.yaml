openapi: 3.1.0
info:
  title: auv-planner
  version: 0.1.0
  summary: Path planning for autonomous underwater vehicles (Deep-Sea A*+).
  description: |
    Classic A* and the improved A* of "Deep-Sea A*+" (weighted evaluation
    `1 − ln P`, five search directions, no corner cutting, Floyd smoothing)
    on occupancy grids, with the paper's path metrics.

    Coordinates: cell `(x, y)` is column `x` (0 = left) and row `y`
    (0 = the first row of the input). Paths are cell coordinates from start
    to goal inclusive; lengths are metres (cells × `resolution_m`).

    Errors are `application/problem+json` (RFC 9457) with a `pointer`
    (RFC 6901) to the offending request field. "No path" is not an error: it
    is a `200` with `found: false`.
  license:
    name: MIT
servers:
  - url: http://127.0.0.1:8080
paths:
  /healthz:
    get:
      summary: Liveness probe
      operationId: healthz
      responses:
        "200":
          description: The process is up.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Health" }
              example: { status: ok }
  /readyz:
    get:
      summary: Readiness probe
      operationId: readyz
      responses:
        "200":
          description: The service accepts plan requests.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Ready" }
              example: { status: ready, plan_slots_free: 2 }
  /api/v1/plan:
    post:
      summary: Plan a path with classic and/or improved A*
      operationId: plan
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/PlanRequest" }
            examples:
              rows:
                summary: A small grid as rows
                value:
                  grid: { rows: ["....@", "....."] }
                  start: { x: 0, y: 0 }
                  goal: { x: 4, y: 1 }
              occupancy:
                summary: A ROS-style occupancy grid with options
                value:
                  grid: { occupancy: { width: 3, height: 2, data: [0, 100, 0, 0, 0, 0] } }
                  start: { x: 0, y: 0 }
                  goal: { x: 2, y: 0 }
                  resolution_m: 0.5
                  planners: [improved_astar]
                  options: { smoothing: true, clearance_m: 0.0 }
      responses:
        "200":
          description: One result per requested planner, in request order.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/PlanResponse" }
              example:
                grid: { width: 5, height: 2, obstacle_rate: 0.1 }
                results:
                  - planner: astar
                    found: true
                    path: [{ x: 0, y: 0 }, { x: 1, y: 0 }, { x: 2, y: 0 }, { x: 3, y: 1 }, { x: 4, y: 1 }]
                    raw_path: [{ x: 0, y: 0 }, { x: 1, y: 0 }, { x: 2, y: 0 }, { x: 3, y: 1 }, { x: 4, y: 1 }]
                    metrics:
                      expanded_nodes: 5
                      raw_path_length_m: 4.414213562373095
                      path_length_m: 4.414213562373095
                      turning_points: 2
                      turning_angle_deg: 90.0
                      turning_angle_rad: 1.5707963267948966
                      planning_time_ms: 0.008
                      heuristic_weight: 1.0
                      obstacle_rate: 0.1
                      fallback_used: false
        "400":
          $ref: "#/components/responses/Problem"
        "413":
          $ref: "#/components/responses/Problem"
        "415":
          $ref: "#/components/responses/Problem"
        "422":
          $ref: "#/components/responses/Problem"
        "503":
          $ref: "#/components/responses/Problem"
  /api/v1/presets:
    get:
      summary: List the built-in preset scenarios
      operationId: listPresets
      responses:
        "200":
          description: The presets.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/PresetList" }
  /api/v1/presets/{name}:
    get:
      summary: A preset as a ready-to-send plan request body
      operationId: getPreset
      parameters:
        - name: name
          in: path
          required: true
          schema: { type: string }
          example: paper-30x30
      responses:
        "200":
          description: A plan request for `POST /api/v1/plan`.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/PlanRequest" }
        "404":
          $ref: "#/components/responses/Problem"
components:
  responses:
    Problem:
      description: A problem document (RFC 9457).
      content:
        application/problem+json:
          schema: { $ref: "#/components/schemas/Problem" }
          example:
            type: "urn:auv-planner:problem:invalid-grid"
            title: Invalid grid
            status: 422
            detail: row 1 has 4 cells but row 0 has 5; all rows must have the same length
            pointer: /grid/rows/1
  schemas:
    Health:
      type: object
      additionalProperties: false
      required: [status]
      properties:
        status: { type: string, const: ok }
    Ready:
      type: object
      additionalProperties: false
      required: [status, plan_slots_free]
      properties:
        status: { type: string, const: ready }
        plan_slots_free:
          type: integer
          minimum: 0
          description: Plan slots free right now (`--max-concurrent-plans`).
    CellInput:
      type: object
      additionalProperties: false
      required: [x, y]
      description: A cell given by a client; out-of-range values are answered with 422.
      properties:
        x: { type: integer, description: Column, 0 = left. }
        y: { type: integer, description: Row, 0 = the first row of the input. }
    Cell:
      type: object
      additionalProperties: false
      required: [x, y]
      properties:
        x: { type: integer, minimum: 0 }
        y: { type: integer, minimum: 0 }
    GridInput:
      description: Exactly one of `rows`, `occupancy` or `movingai`.
      oneOf:
        - type: object
          additionalProperties: false
          required: [rows]
          properties:
            rows:
              type: array
              minItems: 1
              description: |
                Equal-length rows of MovingAI characters: `.` `G` `S` free,
                `@` `O` `T` `W` `#` blocked.
              items: { type: string, minLength: 1 }
        - type: object
          additionalProperties: false
          required: [occupancy]
          properties:
            occupancy: { $ref: "#/components/schemas/OccupancyInput" }
        - type: object
          additionalProperties: false
          required: [movingai]
          properties:
            movingai:
              type: string
              description: The text of a MovingAI `.map` file (LF or CRLF).
    OccupancyInput:
      type: object
      additionalProperties: false
      required: [width, height, data]
      description: ROS `nav_msgs/OccupancyGrid` style, row-major.
      properties:
        width: { type: integer, minimum: 1 }
        height: { type: integer, minimum: 1 }
        data:
          type: array
          description: "`width × height` values: -1 unknown, 0..100 occupancy in percent."
          items: { type: integer, minimum: -1, maximum: 100 }
        occupied_threshold:
          type: [integer, "null"]
          minimum: 1
          maximum: 100
          default: 65
          description: Values at or above this are blocked.
        unknown_is_free:
          type: [boolean, "null"]
          default: false
          description: Treat unknown (-1) cells as free; by default they are blocked.
    PlannerKind:
      type: string
      enum: [astar, improved_astar]
    Heuristic:
      type: string
      enum: [euclidean, octile]
    Options:
      type: object
      additionalProperties: false
      description: Every field optional; `null` means the default.
      properties:
        heuristic:
          description: Distance estimate for both planners (default euclidean, as in the paper).
          oneOf:
            - $ref: "#/components/schemas/Heuristic"
            - type: "null"
        allow_corner_cutting:
          type: [boolean, "null"]
          default: false
          description: |
            Classic A* only: allow a diagonal step past one blocked orthogonal
            cell (the paper's "traditional A*"). Improved A* never cuts corners.
        smoothing:
          type: [boolean, "null"]
          description: Smooth the path; `null` follows the paper (classic raw, improved smoothed).
        heuristic_weight:
          type: [number, "null"]
          minimum: 0
          maximum: 1000
          description: Improved A* only; `w` in `f = g + w·h` instead of `1 − ln P`.
        min_obstacle_rate:
          type: [number, "null"]
          exclusiveMinimum: 0
          maximum: 1
          default: 0.05
          description: Improved A* only; lower clamp of `P` (so `w ≤ 1 − ln 0.05 ≈ 4.0`).
        clearance_m:
          type: [number, "null"]
          minimum: 0
          default: 0
          description: |
            Smoothing shortcuts keep at least this distance from blocked cells,
            metres; at most 32 cells (`32 × resolution_m`).
    PlanRequest:
      type: object
      additionalProperties: false
      required: [grid, start, goal]
      properties:
        grid: { $ref: "#/components/schemas/GridInput" }
        start: { $ref: "#/components/schemas/CellInput" }
        goal: { $ref: "#/components/schemas/CellInput" }
        resolution_m:
          type: number
          exclusiveMinimum: 0
          maximum: 1000000
          default: 1.0
          description: Cell side in metres.
        planners:
          type: [array, "null"]
          minItems: 1
          uniqueItems: true
          items: { $ref: "#/components/schemas/PlannerKind" }
          description: Planners to run, in this order (default both).
        options: { $ref: "#/components/schemas/Options" }
    GridSummary:
      type: object
      additionalProperties: false
      required: [width, height, obstacle_rate]
      properties:
        width: { type: integer, minimum: 1 }
        height: { type: integer, minimum: 1 }
        obstacle_rate:
          type: number
          minimum: 0
          maximum: 1
          description: Blocked cells / all cells of the whole map.
    Metrics:
      type: object
      additionalProperties: false
      required:
        - expanded_nodes
        - raw_path_length_m
        - path_length_m
        - turning_points
        - turning_angle_deg
        - turning_angle_rad
        - planning_time_ms
        - heuristic_weight
        - obstacle_rate
        - fallback_used
      properties:
        expanded_nodes:
          type: integer
          minimum: 0
          description: Nodes taken off the open list and closed (the paper's "traversed nodes"); both passes when the fallback ran.
        raw_path_length_m: { type: number, minimum: 0, description: Length of the cell-by-cell search path. }
        path_length_m: { type: number, minimum: 0, description: Length of the returned waypoint path. }
        turning_points: { type: integer, minimum: 0, description: Interior waypoints of `path` where the heading changes. }
        turning_angle_deg: { type: number, minimum: 0, description: Sum of absolute heading changes along `path`. }
        turning_angle_rad: { type: number, minimum: 0 }
        planning_time_ms: { type: number, minimum: 0, description: Wall time of search and smoothing. }
        heuristic_weight: { type: number, minimum: 0, description: "`w` in `f = g + w·h` (1 for classic A*)." }
        obstacle_rate: { type: number, minimum: 0, maximum: 1, description: "Obstacle rate `P` of the rectangle spanned by start and goal." }
        fallback_used: { type: boolean, description: Improved A* had to search again with eight directions. }
    PlanResult:
      type: object
      additionalProperties: false
      required: [planner, found, path, raw_path, metrics]
      properties:
        planner: { $ref: "#/components/schemas/PlannerKind" }
        found: { type: boolean }
        path:
          type: array
          description: Waypoints from start to goal (smoothed where smoothing is on); empty when not found.
          items: { $ref: "#/components/schemas/Cell" }
        raw_path:
          type: array
          description: The cell-by-cell search path; empty when not found.
          items: { $ref: "#/components/schemas/Cell" }
        metrics: { $ref: "#/components/schemas/Metrics" }
    PlanResponse:
      type: object
      additionalProperties: false
      required: [grid, results]
      properties:
        grid: { $ref: "#/components/schemas/GridSummary" }
        results:
          type: array
          items: { $ref: "#/components/schemas/PlanResult" }
    PresetSummary:
      type: object
      additionalProperties: false
      required: [name, description, width, height, start, goal, resolution_m]
      properties:
        name: { type: string }
        description: { type: string }
        width: { type: integer, minimum: 1 }
        height: { type: integer, minimum: 1 }
        start: { $ref: "#/components/schemas/CellInput" }
        goal: { $ref: "#/components/schemas/CellInput" }
        resolution_m: { type: number, exclusiveMinimum: 0 }
    PresetList:
      type: object
      additionalProperties: false
      required: [presets]
      properties:
        presets:
          type: array
          items: { $ref: "#/components/schemas/PresetSummary" }
    Problem:
      type: object
      required: [type, title, status, detail]
      additionalProperties: false
      properties:
        type:
          type: string
          description: "`urn:auv-planner:problem:<kind>`; the kinds are listed in the README."
        title: { type: string }
        status: { type: integer, minimum: 400, maximum: 599 }
        detail: { type: string, description: What went wrong and what to fix. }
        pointer:
          type: string
          description: JSON pointer (RFC 6901) to the offending field of the request body ("" = the whole document).
