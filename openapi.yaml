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

    Two frames of metres, each named where it is used:
    - the **map frame** (`x_m`/`y_m` of endpoints, `path_m`, no-go zones
      without a georeference): x east, y north (up), from the map's origin
      (a ROS map's `origin`, else the grid's south-west corner);
    - the **grid frame** (simulations and sessions: `TrajectorySample`,
      vehicle states, obstacles' `position_m` and `velocity_mps`, event
      positions): metres from the grid's top-left corner, x along columns,
      y along rows (down), headings from +x towards +y.

    Errors are `application/problem+json` (RFC 9457) with a `pointer`
    (RFC 6901) to the offending request field. "No path" is not an error: it
    is a `200` with `found: false`.

    Authentication is optional: when the server is started with a token
    (`AUV_PLANNER_TOKEN` or `--token-file`), every `/api/` route needs
    `Authorization: Bearer <token>`; a browser's WebSocket may instead offer
    the subprotocols `auv-planner` and `auv-planner.bearer.<token>`. The
    probes, the viewer and `/metrics` stay open.
  license:
    name: MIT
servers:
  - url: http://127.0.0.1:8080
security:
  - {}
  - bearer: []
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
  /openapi.json:
    get:
      summary: This document, completed from the planner registry
      description: |
        `openapi.yaml` with every registered planner's name in
        `PlannerKind` and its own options in `Options`. Open even when a
        token is set.
      operationId: openapi
      responses:
        "200":
          description: The OpenAPI 3.1 document.
          content:
            application/json:
              schema: { type: object }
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
              example: { status: ready, compute_threads: 2, compute_running: 0, compute_queued: 0, compute_queue_max: 256, sessions_active: 0, sessions_max: 256, session_memory_reserved_bytes: 0, session_memory_bytes: 402653184, connections_open: 1, connections_max: 1024, queued_body_bytes: 0, queued_body_bytes_max: 33554432, compute_workspace_bytes: 0, compute_workspace_bytes_max: 50331648 }
        "503":
          description: Every compute thread is busy and requests are missing their deadlines; send work elsewhere until it clears.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Ready" }
  /metrics:
    get:
      summary: Prometheus metrics
      description: |
        OpenMetrics text: `auv_planner_http_requests_total` (by route, method
        and status), `auv_planner_http_request_duration_seconds` (histogram,
        by route), `auv_planner_plans_total` (by planner and `found`),
        `auv_planner_plan_expanded_nodes` (histogram, by planner),
        `auv_planner_shed_total` (by reason: `overloaded`,
        `too_many_sessions`, `rate_limited`, `deadline`,
        `too_many_connections`, `header_timeout`), and the gauges
        `auv_planner_sessions_active`, `auv_planner_compute_running` and
        `auv_planner_compute_queued`. Open even when a token is set.
      operationId: metrics
      responses:
        "200":
          description: The metrics.
          content:
            application/openmetrics-text:
              schema: { type: string }
  /api/v1/plan:
    post:
      summary: Plan a path with classic and/or improved A*
      operationId: plan
      parameters:
        - name: format
          in: query
          required: false
          description: |
            `json` (default): the plan response. `geojson`: an RFC 7946
            FeatureCollection, one LineString Feature per planner with
            coordinates `[lon, lat]` and the metrics in its properties
            (`application/geo+json`; the grid must be georeferenced, else
            422). `qgc`: a QGroundControl `.plan` mission of the first
            planner that found a path, one `NAV_WAYPOINT` (command 16,
            frame 3) per waypoint at altitude `-depth_m`, with the
            request's no-go zones as geofence exclusion polygons (each
            zone's outer ring: a fence has no holes). The query is
            percent-decoded; any other query parameter, a repeated one, or
            a bad value is refused with 400 `bad-query`.
          schema: { type: string, enum: [json, geojson, qgc], default: json }
        - name: depth_m
          in: query
          required: false
          description: With `format=qgc`, the waypoints' depth in metres (their altitude is its negative, 0 at depth 0); out of range, repeated, or with another format it is refused with 400 `bad-query`.
          schema: { type: number, minimum: 0, maximum: 12000 }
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
              ros_map:
                summary: A ROS map_server map (YAML and a PGM), between map-frame points
                value: {"grid": {"ros_map": {"yaml": "image: tiny.pgm\nresolution: 0.5\norigin: [-1.0, -1.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n", "image_base64": "UDIKNSAzCjI1NQoyNTQgMjU0IDI1NCAyNTQgMjU0CjI1NCAwIDAgMjU0IDI1NAoyNTQgMjU0IDI1NCAyNTQgMjU0Cg=="}}, "start": {"x_m": -0.75, "y_m": -0.75}, "goal": {"x_m": 1.25, "y_m": 0.25}, "planners": ["astar"]}
              bathymetry:
                summary: A bathymetry raster (Esri ASCII, degrees) between lat/lon points at 200 m depth
                value: {"grid": {"bathymetry": {"esri_ascii": "ncols 4\nnrows 4\nxllcenter 24.0\nyllcenter 36.0\ncellsize 0.1\nNODATA_value -99999\n-300 -320 -310 -280\n-290 -350 -400 -300\n-250 -380 -420 -310\n-200 -300 -330 -290\n", "min_depth_m": 200, "resolution_m": 2000}}, "start": {"lat": 36.05, "lon": 24.05}, "goal": {"lat": 36.25, "lon": 24.25}, "planners": ["improved_astar"], "options": {"endpoint_tolerance_m": 5000}}
              georef:
                summary: A plain grid put on the Earth, a lat/lon start and a no-go zone in [lon, lat]
                value: {"grid": {"rows": ["......", "..@@..", "......"], "georef": {"origin": {"lat": 36.6, "lon": -122.2}, "resolution_m": 10}}, "start": {"lat": 36.60025, "lon": -122.19995}, "goal": {"x": 5, "y": 1}, "no_go": {"type": "Polygon", "coordinates": [[[-122.1998, 36.6], [-122.1996, 36.6], [-122.1996, 36.6001], [-122.1998, 36.6001], [-122.1998, 36.6]]]}}
      responses:
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Problem"
        "200":
          description: One result per requested planner, in request order.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/PlanResponse" }
              example:
                grid: { width: 5, height: 2, obstacle_rate: 0.1 }
                start: { x: 0, y: 0, x_m: 0.5, y_m: 1.5, moved_m: 0.0 }
                goal: { x: 4, y: 1, x_m: 4.5, y_m: 0.5, moved_m: 0.0 }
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
            application/geo+json:
              schema: { $ref: "#/components/schemas/PlanGeoJson" }
            application/vnd.qgroundcontrol.plan+json:
              schema: { $ref: "#/components/schemas/QgcPlan" }
        "400":
          $ref: "#/components/responses/Problem"
        "408":
          $ref: "#/components/responses/Problem"
        "413":
          $ref: "#/components/responses/Problem"
        "415":
          $ref: "#/components/responses/Problem"
        "422":
          $ref: "#/components/responses/Problem"
        "503":
          $ref: "#/components/responses/Problem"
  /api/v1/grid:
    post:
      summary: Decode a grid form (cells, georeference, depths) for drawing
      operationId: decodeGrid
      description: |
        The grid of any form as the planners see it: rows of `.` and `@`,
        the map frame's origin and resolution, and on georeferenced grids
        the georeference and a lattice of positions (cell corners every
        `step_cells` cells) to interpolate any point's position; a
        bathymetry also gives the depth at every cell's centre. A decoded
        bathymetry plans on the same cells as `rows` with a `georef` of its
        `origin`, `resolution_m` and `central_meridian_deg`. With
        `clearance_m` (a hull's radius plus its margin) `hull_band` samples
        where the hull's centre may not go, as the planners' configuration
        space has it.
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [grid]
              properties:
                grid: { $ref: "#/components/schemas/GridInput" }
                resolution_m: { type: [number, "null"], exclusiveMinimum: 0, maximum: 1000000 }
                clearance_m:
                  type: [number, "null"]
                  minimum: 0
                  description: The hull's radius plus its margin, metres; at most 32 cells (`32 × resolution_m`).
      responses:
        "200":
          description: The decoded grid.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/DecodedGrid" }
        "400":
          $ref: "#/components/responses/Problem"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Problem"
        "408":
          $ref: "#/components/responses/Problem"
        "413":
          $ref: "#/components/responses/Problem"
        "415":
          $ref: "#/components/responses/Problem"
        "422":
          $ref: "#/components/responses/Problem"
        "503":
          $ref: "#/components/responses/Problem"
  /api/v1/planners:
    get:
      summary: The planners a plan request may name
      operationId: listPlanners
      responses:
        "401":
          $ref: "#/components/responses/Unauthorized"
        "200":
          description: Every planner, in the order of `PlannerKind`.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/PlannerList" }
  /api/v1/limits:
    get:
      summary: The bounds this server holds requests and sessions to
      description: |
        Some come from the server's flags (`--max-grid-cells`,
        `--max-obstacles`...), the rest are the API's own. A client can
        bound its inputs by them instead of learning each from a refusal.
      operationId: getLimits
      responses:
        "401":
          $ref: "#/components/responses/Unauthorized"
        "200":
          description: The limits.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Limits" }
  /api/v1/presets:
    get:
      summary: List the built-in preset scenarios
      operationId: listPresets
      responses:
        "401":
          $ref: "#/components/responses/Unauthorized"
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
        "401":
          $ref: "#/components/responses/Unauthorized"
        "200":
          description: A plan request for `POST /api/v1/plan`.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/PlanRequest" }
        "404":
          $ref: "#/components/responses/Problem"
  /api/v1/simulate:
    post:
      summary: Run a whole mission offline (improved A* + DWA on the simulated AUV)
      operationId: simulate
      description: |
        Plans the improved-A* path, then follows it with the DWA controller
        on the vehicle model with a fixed time step until the goal is
        reached, a collision happens or `max_time_s` passes, as fast as the
        machine allows. Deterministic: the same body gives the same
        trajectory. Give a full setup, or `{"scenario": "<id>"}` with any
        field overriding the scenario's.
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/SimRequest" }
            examples:
              scenario:
                summary: A built-in scenario
                value: { scenario: paper-30x30-lateral }
              custom:
                summary: A grid with one crossing obstacle and a static event
                value:
                  grid: { rows: ["..........", "..........", "..........", "..........", ".........."] }
                  start: { x: 0, y: 2 }
                  goal: { x: 9, y: 2 }
                  obstacles:
                    - { id: fish-1, position_m: { x: 5.5, y: 0.2 }, velocity_mps: { x: 0.0, y: 0.3 }, radius_m: 0.3 }
                  static_events: [{ at_s: 3.0, cells: [{ x: 7, y: 0 }] }]
                  max_time_s: 120
                  sample_every: 5
      responses:
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Problem"
        "200":
          description: The mission's trajectory, events and summary.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/SimResponse" }
        "400":
          $ref: "#/components/responses/Problem"
        "408":
          $ref: "#/components/responses/Problem"
        "413":
          $ref: "#/components/responses/Problem"
        "415":
          $ref: "#/components/responses/Problem"
        "422":
          $ref: "#/components/responses/Problem"
        "503":
          $ref: "#/components/responses/Problem"
  /api/v1/sessions:
    get:
      summary: Open a live mission session (WebSocket)
      operationId: sessions
      description: |
        Upgrades to a WebSocket. Frames are JSON text tagged by `type`:
        the client sends `ClientMessage`s (`start`, `add_obstacle`,
        `remove_obstacle`, `add_static`, `pause`, `resume`,
        `set_time_scale`, `stop`), the server answers with
        `ServerMessage`s (`session`, `state`, `event`, `summary`, `error`).
        A bad or out-of-order message gets an `error` frame and the session
        goes on. See the README for an example session. A plain HTTP
        request without the WebSocket handshake headers is answered with
        426 Upgrade Required (400 for a malformed handshake, such as an
        unsupported `Sec-WebSocket-Version`). OpenAPI cannot describe the
        frames themselves; `ClientMessage` and `ServerMessage` below are their
        schemas, and the project's tests check every server frame against
        them.

        Bounds: a message or frame over `--max-body-bytes` closes the
        session with code 1009; a controller whose tick would cost more than
        the documented cost model allows gets an `error` frame; a client that
        takes longer than `--write-timeout-ms` to accept a frame is let go; a
        session with nothing running and no client message for
        `--session-idle-timeout-ms` is closed with code 1000; sessions are
        pinged every 30 s and closed with 1001 when the client has answered
        nothing for 60 s. A browser `Origin` other than this server's own or
        one of `--cors-origins` is refused with 403.
      responses:
        "401":
          $ref: "#/components/responses/Unauthorized"
        "101":
          description: Switching to the WebSocket protocol.
        "400":
          $ref: "#/components/responses/Problem"
        "403":
          $ref: "#/components/responses/Problem"
        "426":
          $ref: "#/components/responses/Problem"
        "503":
          $ref: "#/components/responses/Problem"
  /api/v1/missions:
    get:
      summary: List the mission records, newest first
      operationId: listMissions
      description: |
        Every offline `/simulate` run and every live session has a record,
        kept in memory by default: the last `--max-missions` records
        (200) or `--max-mission-bytes` (128 MiB, as JSON), the oldest
        finished ones evicted first. A live mission's state and simulated
        time are brought up to date at least every second and at every
        event.
      parameters:
        - name: state
          in: query
          description: Only missions in these states, comma-separated.
          schema: { type: string, pattern: "^((running|paused|finished|interrupted|abandoned)(,(running|paused|finished|interrupted|abandoned))*)?$" }
          example: running,paused
        - name: limit
          in: query
          schema: { type: integer, minimum: 0, maximum: 500, default: 50 }
        - name: offset
          in: query
          schema: { type: integer, minimum: 0, default: 0 }
      responses:
        "401":
          $ref: "#/components/responses/Unauthorized"
        "200":
          description: One page of records.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/MissionList" }
        "400":
          $ref: "#/components/responses/Problem"
        "503":
          $ref: "#/components/responses/Problem"
  /api/v1/missions/{id}:
    get:
      summary: A mission's record
      operationId: getMission
      description: |
        The request as run (its scenario resolved into it), every setting
        it used, its events, and once it has ended its summary and
        trajectory (a live mission's trajectory is empty until then).
      parameters:
        - name: id
          in: path
          required: true
          schema: { type: string }
        - name: max_points
          in: query
          description: Thin the trajectory to at most this many samples, evenly spaced, the first and the last kept (at least 2).
          schema: { type: integer, minimum: 0 }
      responses:
        "401":
          $ref: "#/components/responses/Unauthorized"
        "200":
          description: The record.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/MissionRecord" }
        "400":
          $ref: "#/components/responses/Problem"
        "404":
          $ref: "#/components/responses/Problem"
        "503":
          $ref: "#/components/responses/Problem"
    delete:
      summary: Delete a mission's record (not while it runs)
      operationId: deleteMission
      parameters:
        - name: id
          in: path
          required: true
          schema: { type: string }
      responses:
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Problem"
        "204":
          description: Deleted.
        "400":
          $ref: "#/components/responses/Problem"
        "404":
          $ref: "#/components/responses/Problem"
        "409":
          $ref: "#/components/responses/Problem"
        "503":
          $ref: "#/components/responses/Problem"
  /api/v1/missions/{id}/trajectory.csv:
    get:
      summary: A mission's trajectory as CSV
      operationId: getMissionTrajectoryCsv
      description: |
        One row a tick: `t_s,x_m,y_m,heading_rad,surge_mps,yaw_rate_radps,commanded_surge_mps,commanded_yaw_rate_radps,planned_heading_rad,cross_track_error_m,mode,lat,lon`
        (`lat` and `lon` empty off georeferenced grids).
      parameters:
        - name: id
          in: path
          required: true
          schema: { type: string }
      responses:
        "401":
          $ref: "#/components/responses/Unauthorized"
        "200":
          description: The trajectory.
          content:
            text/csv:
              schema: { type: string }
        "400":
          $ref: "#/components/responses/Problem"
        "404":
          $ref: "#/components/responses/Problem"
        "503":
          $ref: "#/components/responses/Problem"
  /api/v1/scenarios:
    get:
      summary: List the built-in simulation scenarios
      operationId: listScenarios
      responses:
        "401":
          $ref: "#/components/responses/Unauthorized"
        "200":
          description: The scenarios.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/ScenarioList" }
  /api/v1/scenarios/{id}:
    get:
      summary: A scenario as a ready-to-send simulation request body
      operationId: getScenario
      parameters:
        - name: id
          in: path
          required: true
          schema: { type: string }
          example: paper-30x30-lateral
      responses:
        "401":
          $ref: "#/components/responses/Unauthorized"
        "200":
          description: A request for `POST /api/v1/simulate`.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/SimRequest" }
        "404":
          $ref: "#/components/responses/Problem"
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
      description: Only when the server has a token configured.
  responses:
    Unauthorized:
      description: The server has a token and the request did not carry it (problem type `unauthorized`).
      headers:
        WWW-Authenticate:
          schema: { type: string, const: 'Bearer realm="auv-planner"' }
      content:
        application/problem+json:
          schema: { $ref: "#/components/schemas/Problem" }
    Problem:
      description: A problem document (RFC 9457).
      headers:
        Retry-After:
          description: Seconds to wait before trying again; on 503 `overloaded` and `too-many-sessions`.
          schema: { type: integer, minimum: 0 }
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
    ClientMessage:
      description: A frame from the client.
      oneOf:
        - type: object
          description: |
            Start a mission: every field of a `SimRequest`, plus `time_scale`
            (simulated seconds per wall second; 1 = real time, 0 = as fast as
            possible; default 1) and `state_every` (send every n-th tick's
            state; default 1).
          required: [type]
          properties:
            type: { const: start }
            time_scale: { type: number, minimum: 0, maximum: 1000 }
            state_every: { type: integer, minimum: 1, maximum: 10000 }
        - type: object
          description: |
            A moving obstacle (a `MovingObstacle`, either form, plus
            `type`); without `appear_at_s` a constant-velocity one is at
            `position_m` now.
          required: [type, id, radius_m]
          properties:
            type: { const: add_obstacle }
            id: { type: string, minLength: 1, maxLength: 64 }
            position_m: { $ref: "#/components/schemas/Xy" }
            velocity_mps: { $ref: "#/components/schemas/Xy" }
            radius_m: { type: number, exclusiveMinimum: 0 }
            appear_at_s: { type: number, minimum: 0 }
            track:
              type: array
              items: { $ref: "#/components/schemas/TrackPoint" }
            hold_at_end: { type: boolean }
            sensing: { $ref: "#/components/schemas/Sensing" }
        - type: object
          additionalProperties: false
          description: |
            A track update of a contact: a fix. It takes effect at the next
            tick; the obstacle keeps its id, its encounter and its history.
            Give the position as `position_m` (grid frame) or `position`
            (lat/lon, georeferenced grids), and optionally the velocity as
            `velocity_mps` (grid frame) or `course_deg` (clockwise from
            north, as AIS gives it) with `speed_mps`; without one (a sonar
            fix) the estimator finds it. `at_s`: when the fix was taken (at
            most 60 s before now, and not before the contact's last
            update); default the next tick. From its first update on, the
            simulation knows the contact only from its reports.
          required: [type, id]
          properties:
            type: { const: update_obstacle }
            id: { type: string, minLength: 1, maxLength: 64 }
            position_m: { $ref: "#/components/schemas/Xy" }
            position: { $ref: "#/components/schemas/GeoPoint" }
            velocity_mps: { $ref: "#/components/schemas/Xy" }
            course_deg: { type: number, minimum: 0, maximum: 360 }
            speed_mps: { type: number, minimum: 0, maximum: 10 }
            at_s: { type: number, minimum: 0, maximum: 1000000 }
        - type: object
          additionalProperties: false
          required: [type, id]
          properties:
            type: { const: remove_obstacle }
            id: { type: string }
        - type: object
          additionalProperties: false
          required: [type, cells]
          properties:
            type: { const: add_static }
            cells:
              type: array
              items: { $ref: "#/components/schemas/CellInput" }
        - type: object
          additionalProperties: false
          description: |
            Replace the current from the next tick on (a forecast update),
            `null` for still water; checked against the mission's grid as
            `current` in `start` is. A mission planned with `objective`
            `time` replans from where the vehicle is (event `replanned`).
          required: [type, current]
          properties:
            type: { const: set_current }
            current:
              oneOf:
                - $ref: "#/components/schemas/CurrentInput"
                - type: "null"
        - type: object
          additionalProperties: false
          required: [type, time_scale]
          properties:
            type: { const: set_time_scale }
            time_scale: { type: number, minimum: 0, maximum: 1000 }
        - type: object
          additionalProperties: false
          required: [type]
          properties:
            type: { enum: [pause, resume, stop] }
    ObstacleState:
      type: object
      additionalProperties: false
      required: [id, position_m, velocity_mps, radius_m]
      properties:
        id: { type: string }
        position_m: { $ref: "#/components/schemas/Xy", description: "Where it truly is (for a `reported` contact, its latest report moved on)." }
        velocity_mps: { $ref: "#/components/schemas/Xy" }
        radius_m: { type: number }
        estimate: { $ref: "#/components/schemas/EstimateView", description: The controller's picture of it (absent when it is seen as it is, or not yet seen). }
        role: { $ref: "#/components/schemas/ColregRole", description: Its role while an encounter with it is active. }
        reported: { type: boolean, description: "The simulation knows it only from track updates." }
    ServerMessage:
      description: A frame from the server.
      oneOf:
        - type: object
          additionalProperties: false
          required: [type, id, mission_id, grid, plan, parameters, time_scale, state_every]
          properties:
            type: { const: session }
            id: { type: string }
            mission_id: { type: string, pattern: "^m-[0-9a-f]{28}$", description: "The mission's record: `GET /api/v1/missions/{mission_id}`." }
            grid: { $ref: "#/components/schemas/GridSummary" }
            plan: { $ref: "#/components/schemas/PlanResult" }
            parameters: { $ref: "#/components/schemas/RunParameters" }
            time_scale: { type: number }
            state_every: { type: integer }
        - type: object
          additionalProperties: false
          required: [type, tick, t_s, vehicle, mode, obstacles]
          properties:
            type: { const: state }
            tick: { type: integer, minimum: 0 }
            t_s: { type: number, minimum: 0 }
            vehicle: { $ref: "#/components/schemas/TrajectorySample" }
            mode: { $ref: "#/components/schemas/ControllerMode" }
            obstacles:
              type: array
              items: { $ref: "#/components/schemas/ObstacleState" }
        - type: object
          additionalProperties: false
          required: [type, event]
          properties:
            type: { const: event }
            event: { $ref: "#/components/schemas/SimEvent" }
        - type: object
          additionalProperties: false
          required: [type, summary]
          properties:
            type: { const: summary }
            summary: { $ref: "#/components/schemas/SimSummary" }
        - type: object
          additionalProperties: false
          required: [type, message]
          properties:
            type: { const: error }
            message: { type: string }
            pointer: { type: string, description: JSON pointer into the offending message. }
    Xy:
      type: object
      additionalProperties: false
      required: [x, y]
      properties:
        x: { type: number }
        y: { type: number }
    VehicleParams:
      type: object
      additionalProperties: false
      description: Planar AUV limits and dynamics; every field optional (defaults shown).
      properties:
        max_surge_mps: { type: number, exclusiveMinimum: 0, maximum: 10000, default: 1.0 }
        max_yaw_rate_radps: { type: number, exclusiveMinimum: 0, maximum: 10000, default: 0.5 }
        max_surge_accel_mps2: { type: number, exclusiveMinimum: 0, maximum: 10000, default: 0.2 }
        max_yaw_accel_radps2: { type: number, exclusiveMinimum: 0, maximum: 10000, default: 0.5 }
        radius_m: { type: number, exclusiveMinimum: 0, maximum: 10000, default: 0.4 }
        surge_time_constant_s: { type: number, exclusiveMinimum: 0, maximum: 10000, default: 1.0 }
        yaw_time_constant_s: { type: number, exclusiveMinimum: 0, maximum: 10000, default: 0.5 }
        hotel_power_w: { type: number, minimum: 0, maximum: 10000, default: 100, description: "Hotel load (sensors, computers, payload), W: the power model is `P = hotel_power_w + drag_power_w_at_1mps · u³`, `u` the speed through the water in m/s." }
        drag_power_w_at_1mps: { type: number, minimum: 0, maximum: 10000, default: 50, description: Propulsion power at 1 m/s through the water, W; it scales as the cube of the speed. }
    DwaParams:
      type: object
      additionalProperties: false
      description: DWA controller parameters; every field optional (defaults shown). See the README.
      properties:
        horizon_s: { type: number, exclusiveMinimum: 0, maximum: 60, default: 3.0 }
        rollout_dt_s: { type: number, exclusiveMinimum: 0, maximum: 10, default: 0.25 }
        window_s: { type: number, exclusiveMinimum: 0, maximum: 60, default: 1.0 }
        surge_samples: { type: integer, minimum: 2, maximum: 101, default: 7 }
        yaw_rate_samples: { type: integer, minimum: 2, maximum: 101, default: 15 }
        lookahead_m: { type: number, exclusiveMinimum: 0, maximum: 10000, default: 2.0 }
        min_lookahead_m: { type: number, exclusiveMinimum: 0, maximum: 10000, default: 0.5 }
        lookahead_time_s: { type: number, exclusiveMinimum: 0, maximum: 1000, default: 2.0 }
        safety_distance_m: { type: number, minimum: 0, maximum: 10000, default: 0.5 }
        static_margin_m: { type: number, minimum: 0, maximum: 10000, default: 0.03 }
        static_clearance_cap_m:
          type: number
          exclusiveMinimum: 0
          maximum: 10000
          default: 0.15
          description: Static gaps beyond the margin above this score full clearance, m; where the global path itself passes closer, its own gap (less the margin) is the cap.
        dynamic_clearance_cap_m: { type: number, exclusiveMinimum: 0, maximum: 10000, default: 0.3 }
        path_distance_cap_m: { type: number, exclusiveMinimum: 0, maximum: 10000, default: 1.0 }
        heading_weight: { type: number, minimum: 0, maximum: 10000, default: 1.0 }
        clearance_weight: { type: number, minimum: 0, maximum: 10000, default: 0.8 }
        speed_weight: { type: number, minimum: 0, maximum: 10000, default: 0.8 }
        path_weight: { type: number, minimum: 0, maximum: 10000, default: 1.0 }
        progress_weight:
          type: number
          minimum: 0
          maximum: 10000
          default: 1.0
          description: Weight of the progress a roll-out makes along the global path (how far its end's projection is ahead of the vehicle's, saturating at `progress_cap_m`).
        progress_cap_m: { type: number, exclusiveMinimum: 0, maximum: 10000, default: 0.5, description: "Progress along the path above this scores full, m." }
        corner_cut_m:
          type: number
          exclusiveMinimum: 0
          maximum: 10000
          default: 0.3
          description: The speed target at each corner of the path is the speed whose turning circle at the largest yaw rate cuts the corner by this much, m (braking towards it at half the deceleration).
        stop_dwell_s:
          type: number
          minimum: 0
          maximum: 60
          default: 5.0
          description: A stop is safe only if no moving obstacle reaches the stopped vehicle within this long after it, s.
    MovingObstacle:
      description: |
        A moving obstacle: a circle moving at constant velocity from
        `position_m` (its position at `appear_at_s`), or one that follows a
        `track` of timed waypoints piecewise-linearly (it can turn, stop
        and speed up; it appears at the first point and is gone after the
        last unless `hold_at_end`). Either moves at most 10 m/s (faster is a
        422). Grid frame (y down the rows), as everything in a simulation.
        With `sensing` (its own, or the run's) the controller sees it only
        through the contact estimator's picture of its noisy fixes;
        without, as it is.
      oneOf:
        - type: object
          additionalProperties: false
          required: [id, position_m, velocity_mps, radius_m]
          properties:
            id: { type: string, minLength: 1, maxLength: 64 }
            position_m: { $ref: "#/components/schemas/Xy" }
            velocity_mps: { $ref: "#/components/schemas/Xy" }
            radius_m: { type: number, exclusiveMinimum: 0, maximum: 1000 }
            appear_at_s: { type: [number, "null"], minimum: 0, maximum: 1000000, default: 0 }
            sensing:
              oneOf: [{ $ref: "#/components/schemas/Sensing" }, { type: "null" }]
        - type: object
          additionalProperties: false
          required: [id, track, radius_m]
          properties:
            id: { type: string, minLength: 1, maxLength: 64 }
            track:
              type: array
              minItems: 1
              maxItems: 1000
              description: Waypoints in increasing time (a single one only with `hold_at_end`).
              items: { $ref: "#/components/schemas/TrackPoint" }
            hold_at_end: { type: [boolean, "null"], default: false, description: "Whether it stays at its last point (else it is gone after it)." }
            radius_m: { type: number, exclusiveMinimum: 0, maximum: 1000 }
            sensing:
              oneOf: [{ $ref: "#/components/schemas/Sensing" }, { type: "null" }]
    TrackPoint:
      type: object
      additionalProperties: false
      required: [t_s, position_m]
      properties:
        t_s: { type: number, minimum: 0, maximum: 1000000 }
        position_m: { $ref: "#/components/schemas/Xy" }
    Sensing:
      type: object
      additionalProperties: false
      description: |
        A simulated sensor: fixes of the obstacle's true position (and
        velocity, if `velocity_sigma_mps` is given) with Gaussian noise,
        every `period_s`, each lost with probability `dropout`; the same
        `seed` gives the same fixes (each obstacle draws from its own
        stream).
      properties:
        position_sigma_m: { type: number, minimum: 0, maximum: 1000, default: 0.3 }
        velocity_sigma_mps:
          type: [number, "null"]
          minimum: 0
          maximum: 100
          default: null
          description: "Standard deviation of a velocity fix; null: fixes carry no velocity (a sonar's), the estimator finds it."
        period_s: { type: number, minimum: 0.01, maximum: 3600, default: 1 }
        dropout: { type: number, minimum: 0, maximum: 0.99, default: 0 }
        seed: { type: integer, minimum: 0, maximum: 18446744073709551615, default: 1 }
    EstimatorParams:
      type: object
      additionalProperties: false
      description: |
        The contact estimator: a constant-velocity Kalman filter per
        contact over position and velocity. Between fixes its covariance
        grows by a white-noise acceleration; a fix whose normalised
        innovation squared passes `manoeuvre_gate` is a manoeuvre, and is
        taken with `manoeuvre_accel_sigma_mps2` instead. The controller's
        safety distance to a contact is widened by `sigmas` times the
        standard deviation of its position along the worst axis, at most
        `max_widening_m`.
      properties:
        accel_sigma_mps2: { type: number, minimum: 0, maximum: 10, default: 0.03, description: "Root of the spectral density of the white acceleration between fixes, m/s² per √(1/s)." }
        manoeuvre_accel_sigma_mps2: { type: number, minimum: 0, maximum: 100, default: 1 }
        manoeuvre_gate: { type: number, minimum: 0.1, maximum: 1000000, default: 13.8, description: "χ² (2 degrees of freedom; a fix with a velocity has 4, halved) past which a fix is a manoeuvre: 13.8 is 99.9 %." }
        position_sigma_m: { type: number, minimum: 0.001, maximum: 1000, default: 0.5, description: Standard deviation of a position in a track update. }
        velocity_sigma_mps: { type: number, minimum: 0.001, maximum: 100, default: 0.2, description: Standard deviation of a velocity in a track update. }
        initial_speed_sigma_mps: { type: number, minimum: 0.001, maximum: 100, default: 2, description: Standard deviation of a new contact's velocity before a fix gives it. }
        drop_after_s: { type: number, minimum: 0.1, maximum: 3600, default: 10, description: A contact with no fix for this long is dropped from the picture. }
        sigmas: { type: number, minimum: 0, maximum: 10, default: 2 }
        max_widening_m: { type: number, minimum: 0, maximum: 100, default: 2, description: "The widening's ceiling: a contact known from one fix (its velocity unknown) would otherwise fill the water around it." }
    ColregParams:
      type: object
      additionalProperties: false
      description: |
        The COLREG behaviour (Rules 13–17; see docs/traffic.md).
        `enabled: false` leaves every contact to the DWA alike (roles are
        still reported and judged).
      properties:
        enabled: { type: boolean, default: true }
        min_turn_deg: { type: number, minimum: 0, maximum: 90, default: 30, description: "Smallest course alteration that is readily apparent (Rule 8)." }
        max_turn_deg: { type: number, minimum: 0, maximum: 180, default: 90, description: Largest course alteration tried; at least `min_turn_deg`. }
        pass_margin_m: { type: number, minimum: 0, maximum: 100, default: 1, description: A manoeuvre's straight course passes this far beyond the safety distance. }
        stand_on_tcpa_s: { type: number, minimum: 0, maximum: 600, default: 15, description: "A stand-on vessel acts once the closest approach on present courses is under the safety distance and this close in time (Rule 17(a)(ii))." }
    ColregRole:
      type: string
      enum: [head_on, overtaking, being_overtaken, crossing_give_way, crossing_stand_on]
      description: "`overtaking`: we overtake it; `crossing_give_way`: it is on our starboard side."
    ColregAction:
      type: string
      enum: [turn_starboard, turn_port, slow, stand_on, pass_offset]
    ColregTrigger:
      type: object
      additionalProperties: false
      required: [cpa_m, tcpa_s, range_m, bearing_deg]
      properties:
        cpa_m: { type: number, description: "Closest approach on present courses, centre to centre." }
        tcpa_s: { type: number }
        range_m: { type: number }
        bearing_deg: { type: number, description: The contact's bearing from our course, positive to starboard. }
    ColregRecord:
      type: object
      additionalProperties: false
      required: [obstacle_id, role, action, start_s, end_s, max_starboard_turn_deg, min_speed_fraction, checks, complied]
      properties:
        obstacle_id: { type: string }
        role: { $ref: "#/components/schemas/ColregRole" }
        action: { $ref: "#/components/schemas/ColregAction" }
        start_s: { type: number }
        end_s: { type: number }
        triggered_s: { type: number, description: When a stand-on vessel acted. }
        min_separation_m: { type: number, description: "Closest true approach during the encounter, surface to surface; absent when its vessel was not there at any tick of it (see not_judged)." }
        cpa_s: { type: number }
        max_starboard_turn_deg: { type: number }
        min_speed_fraction: { type: number }
        checks:
          type: array
          items:
            type: object
            additionalProperties: false
            required: [rule, passed, detail]
            properties:
              rule: { type: string, description: "The COLREG rule checked: 8, 14, 15, 16 or 17." }
              passed: { type: boolean }
              detail: { type: string }
        complied: { type: boolean }
        not_judged:
          type: string
          description: "Why the role's own rule could not be judged, and the record counts in no compliance rate: a head-on encounter closest at its last tick, its vessel gone or the risk over while the range was still closing, or not passed yet in a live report (no Rule 14 check; `complied` is Rule 8's alone), or a vessel not there at any tick of the encounter while the controller still saw its track (no check, no closest approach)."
    EstimateView:
      type: object
      additionalProperties: false
      required: [position_m, velocity_mps, sigma_major_m, sigma_minor_m, sigma_angle_rad, uncertainty_m, fixes, last_fix_s]
      properties:
        position_m: { $ref: "#/components/schemas/Xy" }
        velocity_mps: { $ref: "#/components/schemas/Xy" }
        sigma_major_m: { type: number, minimum: 0, description: "The position's 1σ ellipse: semi-major axis." }
        sigma_minor_m: { type: number, minimum: 0 }
        sigma_angle_rad: { type: number, description: "The major axis's angle from +x towards +y (grid frame)." }
        uncertainty_m: { type: number, minimum: 0, description: "The safety distance's widening (`sigmas` × the semi-major axis)." }
        fixes: { type: integer, minimum: 0 }
        last_fix_s: { type: number }
    StaticEventInput:
      type: object
      additionalProperties: false
      required: [at_s, cells]
      properties:
        at_s: { type: number, minimum: 0, maximum: 400000 }
        cells:
          type: array
          items: { $ref: "#/components/schemas/CellInput" }
    SimRequest:
      type: object
      additionalProperties: false
      description: |
        A mission: `grid`, `start`, `goal` (as in a plan request) and the
        optional fields below, or a `scenario` id whose fields any other
        field given here overrides.
      properties:
        scenario: { type: [string, "null"] }
        grid:
          oneOf: [{ $ref: "#/components/schemas/GridInput" }, { type: "null" }]
        start:
          oneOf: [{ $ref: "#/components/schemas/EndpointInput" }, { type: "null" }]
        goal:
          oneOf: [{ $ref: "#/components/schemas/EndpointInput" }, { type: "null" }]
        resolution_m: { type: [number, "null"], exclusiveMinimum: 0, maximum: 1000000, default: 1.0, description: "Cell side; a ROS map, a bathymetry or a `georef` gives its own (a different value is refused)." }
        no_go:
          description: No-go zones, blocked before planning (as in a plan request).
          oneOf:
            - $ref: "#/components/schemas/NoGoInput"
            - type: "null"
        current:
          description: The water's motion (default still); the vehicle drifts with it.
          oneOf:
            - $ref: "#/components/schemas/CurrentInput"
            - type: "null"
        start_heading_rad:
          type: [number, "null"]
          description: Initial heading (default along the first segment of the plan).
        vehicle:
          oneOf: [{ $ref: "#/components/schemas/VehicleParams" }, { type: "null" }]
        dwa:
          oneOf: [{ $ref: "#/components/schemas/DwaParams" }, { type: "null" }]
        planner:
          oneOf: [{ $ref: "#/components/schemas/PlannerKind" }, { type: "null" }]
          description: |
            The global planner of the first plan and every replan (default
            `improved_astar`). It must plan for a hull: `jps` is refused.
        options:
          description: |
            Options of the plans. The plan is always for the
            vehicle's hull (`vehicle.radius_m`; `vehicle_radius_m` here is
            refused), `safety_margin_m` defaults to 0.1 m,
            `clearance_weight` to 5 (0 for planners without a clearance
            cost) and `clearance_m` to the hull radius
            plus the static margin.
          oneOf: [{ $ref: "#/components/schemas/Options" }, { type: "null" }]
        obstacles:
          type: [array, "null"]
          items: { $ref: "#/components/schemas/MovingObstacle" }
        static_events:
          type: [array, "null"]
          items: { $ref: "#/components/schemas/StaticEventInput" }
        dt_s: { type: [number, "null"], minimum: 0.01, maximum: 1, default: 0.1 }
        max_time_s:
          type: [number, "null"]
          exclusiveMinimum: 0
          maximum: 400000
          default: 600
          description: |
            The run ends with `timeout` at this simulated time, s. Offline
            runs go up to 400 000 s (a chart-scale transit; `max_time_s /
            dt_s` at most 4 000 000 ticks, and the deadline bounds the work);
            a live session up to 3600 s.
        goal_tolerance_m: { type: [number, "null"], exclusiveMinimum: 0, maximum: 1000, default: 0.5 }
        encounter_horizon_s: { type: [number, "null"], exclusiveMinimum: 0, maximum: 600, default: 20 }
        sample_every: { type: [integer, "null"], minimum: 1, maximum: 100000, default: 1 }
        stall_time_s:
          type: [number, "null"]
          exclusiveMinimum: 0
          maximum: 400000
          default: 15
          description: The vehicle has stalled when its progress along the path stays under `stall_progress_m` for this long.
        stall_progress_m: { type: [number, "null"], exclusiveMinimum: 0, maximum: 1000, default: 0.5, description: Progress along the path that counts as moving on. }
        max_recoveries:
          type: [integer, "null"]
          minimum: 0
          maximum: 20
          default: 3
          description: Recoveries (replan around the stalled area, turn in place) before the run ends `stalled`.
        sensing:
          description: How every obstacle without its own `sensing` is sensed (default they are seen as they are).
          oneOf: [{ $ref: "#/components/schemas/Sensing" }, { type: "null" }]
        estimator:
          oneOf: [{ $ref: "#/components/schemas/EstimatorParams" }, { type: "null" }]
        colreg:
          oneOf: [{ $ref: "#/components/schemas/ColregParams" }, { type: "null" }]
        hold_s:
          type: [number, "null"]
          minimum: 0
          maximum: 60
          default: 0
          description: |
            Offline runs only (a session refuses it). While nothing is near,
            the controller's command is held for up to this long: the
            vehicle model still steps every `dt_s` and every tick is still
            checked for collisions, the goal and stalls, but the controller
            is not asked again until the hold ends. A hold is taken only on
            a straight stretch of the path, the vehicle steady on it, with
            the goal, blocked cells and every moving obstacle beyond the
            controller's reach for the hold and the encounter horizon after
            it, the current the same along the way and no static event due.
            0: the controller is asked every tick, as in the paper. Long
            transits (hundreds of km) take 10 to 30 s of holds.
    SimParams:
      type: object
      additionalProperties: false
      required: [dt_s, max_time_s, goal_tolerance_m, encounter_horizon_s, sample_every, stall_time_s, stall_progress_m, max_recoveries, hold_s, estimator, colreg]
      properties:
        dt_s: { type: number }
        max_time_s: { type: number }
        goal_tolerance_m: { type: number }
        encounter_horizon_s: { type: number }
        sample_every: { type: integer }
        stall_time_s: { type: number }
        stall_progress_m: { type: number }
        max_recoveries: { type: integer, minimum: 0 }
        hold_s: { type: number, minimum: 0, description: "Longest hold of the controller's command, s (0: asked every tick)." }
        sensing: { $ref: "#/components/schemas/Sensing" }
        estimator: { $ref: "#/components/schemas/EstimatorParams" }
        colreg: { $ref: "#/components/schemas/ColregParams" }
    RunParameters:
      type: object
      additionalProperties: false
      required: [planner, vehicle, dwa, sim, plan_clearance_m, plan_required_clearance_m, plan_safety_margin_m, plan_clearance_weight]
      properties:
        planner: { $ref: "#/components/schemas/PlannerKind" }
        vehicle: { $ref: "#/components/schemas/VehicleParams" }
        dwa: { $ref: "#/components/schemas/DwaParams" }
        sim: { $ref: "#/components/schemas/SimParams" }
        plan_clearance_m: { type: number, minimum: 0, description: Smoothing clearance of the plan. }
        plan_required_clearance_m: { type: number, minimum: 0, description: "Clearance the plan keeps for the hull: the vehicle's radius plus the safety margin." }
        plan_safety_margin_m: { type: number, minimum: 0 }
        plan_clearance_weight: { type: number, minimum: 0, description: Soft clearance cost weight of the plan. }
    ControllerMode:
      type: string
      enum: [tracking, avoiding, blocked, recovering]
      description: >-
        `tracking` the global path; `avoiding` a moving obstacle on a
        collision course; `blocked`, no admissible command (braking along the
        last arc, or moving away from an obstacle that would reach the
        vehicle anyway); `recovering` from a stall (turning in place towards
        a new path).
    TrajectorySample:
      type: object
      additionalProperties: false
      required: [t_s, x_m, y_m, heading_rad, surge_mps, yaw_rate_radps, commanded_surge_mps, commanded_yaw_rate_radps, planned_heading_rad, cross_track_error_m, mode]
      properties:
        t_s: { type: number, minimum: 0 }
        x_m: { type: number, description: "Grid frame: metres from the grid's left edge." }
        y_m: { type: number, description: "Grid frame: metres from the grid's top edge (down the rows)." }
        heading_rad: { type: number, description: "Grid frame: from +x towards +y (rows grow downwards)." }
        surge_mps: { type: number, minimum: 0 }
        yaw_rate_radps: { type: number }
        commanded_surge_mps: { type: number }
        commanded_yaw_rate_radps: { type: number }
        planned_heading_rad: { type: number, description: Heading of the global path segment being followed. }
        cross_track_error_m: { type: number, minimum: 0 }
        mode: { $ref: "#/components/schemas/ControllerMode" }
        lat: { type: number, minimum: -90, maximum: 90, description: On georeferenced grids, the vehicle's position. }
        lon: { type: number, minimum: -180, maximum: 180 }
    Encounter:
      type: object
      additionalProperties: false
      required: [kind, side, cpa_time_s, cpa_distance_m, collision_point_m, t1_s, t2_s]
      properties:
        kind: { type: string, enum: [head_on, overtaking, crossing] }
        side: { type: string, enum: [port, starboard, ahead] }
        cpa_time_s: { type: number, minimum: 0, description: Time to the closest point of approach. }
        cpa_distance_m: { type: number, minimum: 0, description: Centre distance at the closest point of approach. }
        collision_point_m:
          description: Virtual collision point P where the courses cross (null when they cross behind one of them).
          oneOf:
            - $ref: "#/components/schemas/Xy"
            - type: "null"
        t1_s: { type: [number, "null"], description: Time the AUV needs to reach P. }
        t2_s: { type: [number, "null"], description: Time the obstacle needs to reach P. }
    ReplanInfo:
      type: object
      additionalProperties: false
      required: [path, path_length_m, expanded_nodes, planning_time_ms]
      properties:
        path:
          type: array
          items: { $ref: "#/components/schemas/Cell" }
        path_length_m: { type: number, minimum: 0 }
        expanded_nodes: { type: integer, minimum: 0 }
        planning_time_ms: { type: number, minimum: 0 }
    SimEvent:
      type: object
      additionalProperties: false
      required: [seq, t_s, kind, position_m]
      properties:
        seq: { type: integer, minimum: 1, description: "The event's number in its mission, from 1, with no gaps." }
        t_s: { type: number, minimum: 0 }
        kind:
          type: string
          enum: [encounter, colreg_action, avoidance_started, avoidance_cleared, static_added, replanned, replan_failed, obstacle_added, obstacle_removed, current_changed, goal_reached, collision, timeout, no_path, stalled, recovery_started, stopped]
        obstacle_id: { type: string }
        encounter: { $ref: "#/components/schemas/Encounter" }
        role: { $ref: "#/components/schemas/ColregRole" }
        action: { $ref: "#/components/schemas/ColregAction" }
        trigger: { $ref: "#/components/schemas/ColregTrigger", description: The values the role or the action was decided on. }
        cells:
          type: array
          items: { $ref: "#/components/schemas/Cell" }
        replan: { $ref: "#/components/schemas/ReplanInfo" }
        no_path: { $ref: "#/components/schemas/NoPath" }
        position_m: { $ref: "#/components/schemas/Xy" }
        detail: { type: string }
    SimSummary:
      type: object
      additionalProperties: false
      required: [total_time_s, distance_travelled_m, energy_used_kj, turning_points, turning_angle_deg, min_clearance_m, min_obstacle_clearance_m, max_cross_track_error_m, encounters, replans, stalls, planning_time_ms, expanded_nodes, held_ticks, reached_goal, collided, end_reason, colreg]
      properties:
        total_time_s: { type: number, minimum: 0 }
        distance_travelled_m: { type: number, minimum: 0 }
        energy_used_kj: { type: number, minimum: 0, description: "Energy the vehicle drew: `∫ (hotel_power_w + drag_power_w_at_1mps · u³) dt`, `u` its speed through the water each tick." }
        turning_points: { type: integer, minimum: 0, description: Of the travelled path, simplified to 0.2 m first. }
        turning_angle_deg: { type: number, minimum: 0 }
        min_clearance_m: { type: number, description: Smallest surface gap to any obstacle, static or moving. }
        min_obstacle_clearance_m: { type: [number, "null"], description: Smallest surface gap to a moving obstacle. }
        max_cross_track_error_m: { type: number, minimum: 0 }
        encounters: { type: integer, minimum: 0 }
        replans: { type: integer, minimum: 0 }
        stalls: { type: integer, minimum: 0, description: Times the vehicle stalled (no progress for `stall_time_s`). }
        planning_time_ms: { type: number, minimum: 0 }
        expanded_nodes: { type: integer, minimum: 0 }
        held_ticks: { type: integer, minimum: 0, description: "Ticks run on a held command, the controller not asked (`hold_s`)." }
        reached_goal: { type: boolean }
        collided: { type: boolean }
        colreg:
          type: array
          description: "The COLREG report: every encounter's role, action, closest approach and whether it complied, in the order they ended."
          items: { $ref: "#/components/schemas/ColregRecord" }
        end_reason:
          oneOf:
            - type: string
              enum: [goal_reached, collision, timeout, no_path, stalled, stopped]
            - type: "null"
    MissionState:
      type: string
      enum: [running, paused, finished, interrupted, abandoned]
      description: "`interrupted`: the server stopped (a restart) while it ran; `abandoned`: its controlling client went away."
    MissionMap:
      type: object
      additionalProperties: false
      required: [grid, resolution_m, start, goal]
      properties:
        scenario: { type: string }
        grid: { $ref: "#/components/schemas/GridSummary" }
        resolution_m: { type: number, exclusiveMinimum: 0 }
        start: { $ref: "#/components/schemas/Cell" }
        goal: { $ref: "#/components/schemas/Cell" }
    MissionInfo:
      type: object
      additionalProperties: false
      required: [id, kind, state, map, sim_t_s, started_unix_ms, replica, events]
      properties:
        id: { type: string, pattern: "^m-[0-9a-f]{28}$" }
        kind: { type: string, enum: [offline, live] }
        state: { $ref: "#/components/schemas/MissionState" }
        map: { $ref: "#/components/schemas/MissionMap" }
        sim_t_s: { type: number, minimum: 0 }
        started_unix_ms: { type: integer, minimum: 0 }
        ended_unix_ms: { type: integer, minimum: 0 }
        outcome: { type: string, enum: [goal_reached, collision, timeout, no_path, stalled, stopped] }
        replica: { type: string, description: "The server that runs or ran it (`--replica`, by default `$HOSTNAME`)." }
        events: { type: integer, minimum: 0, description: Events recorded so far. }
    MissionList:
      type: object
      additionalProperties: false
      required: [missions, total, offset, limit]
      properties:
        missions:
          type: array
          items: { $ref: "#/components/schemas/MissionInfo" }
        total: { type: integer, minimum: 0, description: Records that match, over all pages. }
        offset: { type: integer, minimum: 0 }
        limit: { type: integer, minimum: 0 }
    MissionRecord:
      description: A mission's `MissionInfo` fields, with its request, settings, events, summary and trajectory.
      type: object
      additionalProperties: false
      required: [id, kind, state, map, sim_t_s, started_unix_ms, replica, events, request, parameters, event_log, trajectory]
      properties:
        id: { type: string, pattern: "^m-[0-9a-f]{28}$" }
        kind: { type: string, enum: [offline, live] }
        state: { $ref: "#/components/schemas/MissionState" }
        map: { $ref: "#/components/schemas/MissionMap" }
        sim_t_s: { type: number, minimum: 0 }
        started_unix_ms: { type: integer, minimum: 0 }
        ended_unix_ms: { type: integer, minimum: 0 }
        outcome: { type: string, enum: [goal_reached, collision, timeout, no_path, stalled, stopped] }
        replica: { type: string, description: "The server that runs or ran it (`--replica`, by default `$HOSTNAME`)." }
        events: { type: integer, minimum: 0, description: Events recorded so far. }
        request: { $ref: "#/components/schemas/SimRequest" }
        parameters: { $ref: "#/components/schemas/RunParameters" }
        event_log:
          type: array
          items: { $ref: "#/components/schemas/SimEvent" }
        summary: { $ref: "#/components/schemas/SimSummary" }
        trajectory:
          type: array
          items: { $ref: "#/components/schemas/TrajectorySample" }
    SimResponse:
      type: object
      additionalProperties: false
      required: [reached_goal, collided, grid, plan, parameters, trajectory, events, summary]
      properties:
        mission_id: { type: string, pattern: "^m-[0-9a-f]{28}$", description: "The run's record: `GET /api/v1/missions/{mission_id}`." }
        reached_goal: { type: boolean }
        collided: { type: boolean }
        grid: { $ref: "#/components/schemas/GridSummary" }
        plan: { $ref: "#/components/schemas/PlanResult" }
        parameters: { $ref: "#/components/schemas/RunParameters" }
        trajectory:
          type: array
          items: { $ref: "#/components/schemas/TrajectorySample" }
        events:
          type: array
          items: { $ref: "#/components/schemas/SimEvent" }
        summary: { $ref: "#/components/schemas/SimSummary" }
    ScenarioList:
      type: object
      additionalProperties: false
      required: [scenarios]
      properties:
        scenarios:
          type: array
          items:
            type: object
            additionalProperties: false
            required: [id, description]
            properties:
              id: { type: string }
              description: { type: string }
    Health:
      type: object
      additionalProperties: false
      required: [status]
      properties:
        status: { type: string, const: ok }
    Ready:
      type: object
      additionalProperties: false
      required: [status, compute_threads, compute_running, compute_queued, compute_queue_max, sessions_active, sessions_max, session_memory_reserved_bytes, session_memory_bytes, connections_open, connections_max, queued_body_bytes, queued_body_bytes_max, compute_workspace_bytes, compute_workspace_bytes_max]
      properties:
        status:
          type: string
          enum: [ready, saturated]
          description: "`saturated` (with 503) while every compute thread is busy and requests missed their deadlines within the last 2 s."
        compute_threads:
          type: integer
          minimum: 1
          description: Threads computing plans and simulations (`--max-concurrent-plans`).
        compute_running: { type: integer, minimum: 0, description: Computations running now. }
        compute_queued: { type: integer, minimum: 0, description: Computations waiting for a thread. }
        compute_queue_max:
          type: integer
          minimum: 0
          description: Most computations that may wait (`--max-queued-plans`); past it, 503.
        sessions_active: { type: integer, minimum: 0 }
        sessions_max: { type: integer, minimum: 0, description: "`--max-sessions`" }
        session_memory_reserved_bytes:
          type: integer
          minimum: 0
          description: Memory the live missions have reserved (each its bound, at `start`).
        session_memory_bytes: { type: integer, minimum: 0, description: "`--session-memory-bytes`" }
        connections_open: { type: integer, minimum: 0, description: Open connections, WebSocket sessions included. }
        connections_max: { type: integer, minimum: 0, description: "`--max-connections`" }
        queued_body_bytes: { type: integer, minimum: 0, description: Request body bytes waiting for a compute thread. }
        queued_body_bytes_max: { type: integer, minimum: 0, description: "`--max-queued-body-bytes`; past it, 503." }
        compute_workspace_bytes: { type: integer, minimum: 0, description: "Bytes the compute threads' planning workspaces keep between requests (every planner's buffers: 12 bytes a cell for A*, 16 for jps and theta_star)." }
        compute_workspace_bytes_max: { type: integer, minimum: 0, description: "What they may keep: 24 MiB a thread; a larger workspace is freed after its request." }
    CellInput:
      type: object
      additionalProperties: false
      required: [x, y]
      description: A cell given by a client; out-of-range values are answered with 422.
      properties:
        x: { type: integer, description: Column, 0 = left. }
        y: { type: integer, description: Row, 0 = the first row of the input. }
    EndpointInput:
      description: |
        A start or goal: a cell `{x, y}`, map-frame metres `{x_m, y_m}`
        (the ROS map frame for a ROS map, east/north of the south-west
        corner otherwise), or a WGS-84 position `{lat, lon}` on a
        georeferenced grid. A point outside the map, or on a blocked cell
        with no free cell within `options.endpoint_tolerance_m`, is a 422
        that names the point and the cell.
      oneOf:
        - $ref: "#/components/schemas/CellInput"
        - type: object
          additionalProperties: false
          required: [x_m, y_m]
          properties:
            x_m: { type: number, minimum: -1000000000, maximum: 1000000000 }
            y_m: { type: number, minimum: -1000000000, maximum: 1000000000 }
        - $ref: "#/components/schemas/GeoPoint"
    GeoPoint:
      type: object
      additionalProperties: false
      required: [lat, lon]
      description: A WGS-84 position, degrees.
      properties:
        lat: { type: number, minimum: -84, maximum: 84, description: "Degrees north (the projection serves ±84°)." }
        lon: { type: number, minimum: -180, maximum: 180, description: Degrees east. }
    GeoPointOut:
      type: object
      additionalProperties: false
      required: [lat, lon]
      description: A WGS-84 position, degrees.
      properties:
        lat: { type: number, minimum: -90, maximum: 90 }
        lon: { type: number, minimum: -180, maximum: 180 }
    GeorefInput:
      type: object
      additionalProperties: false
      required: [origin, resolution_m]
      description: |
        Puts a `rows`, `occupancy`, `movingai` or `ros_map` grid on the
        Earth: `origin` is the position of its south-west corner (the
        lower-left corner of its last row's first cell), `resolution_m` its
        cell side (a ROS map's must equal its YAML's). The map frame is then
        a WGS-84 transverse Mercator projection on a meridian through about
        the map's centre; a map may span at most 1200 km each way.
      properties:
        origin: { $ref: "#/components/schemas/GeoPoint" }
        resolution_m: { type: number, exclusiveMinimum: 0, maximum: 1000000 }
        central_meridian_deg:
          type: [number, "null"]
          minimum: -180
          maximum: 180
          description: The projection's central meridian (default through about the map's centre; at most 600 km from it). `POST /api/v1/grid` reports a bathymetry's, so that its decoded rows plan on the same cells.
    BathymetryInput:
      type: object
      additionalProperties: false
      required: [esri_ascii, min_depth_m]
      description: |
        A geographic elevation raster (Esri ASCII grid: `ncols`, `nrows`,
        `xllcorner`/`xllcenter`, `yllcorner`/`yllcenter`, `cellsize` in
        degrees, optional `NODATA_value`, then the rows, the northernmost
        first; values are elevation in metres, negative below sea level),
        resampled onto a north-up metric grid in the WGS-84 transverse
        Mercator projection on the raster's central meridian. Elevations
        are interpolated bilinearly; a cell is navigable when the depth at
        its centre, its four corners and every raster value inside it is at
        least `min_depth_m`. Land, NODATA and points off the raster are
        blocked.
      properties:
        esri_ascii: { type: string }
        min_depth_m: { type: number, minimum: 0, maximum: 12000 }
        resolution_m:
          type: [number, "null"]
          exclusiveMinimum: 0
          maximum: 1000000
          description: The metric grid's cell side (default the raster's own at its centre, the shorter of its two sides).
    GeorefSummary:
      type: object
      additionalProperties: false
      required: [projection, central_meridian_deg, latitude_of_origin_deg, origin, origin_m, resolution_m]
      properties:
        projection:
          type: string
          enum: [transverse_mercator]
          description: WGS-84 transverse Mercator (Poder/Engsager), scale 1 on the central meridian.
        central_meridian_deg: { type: number }
        latitude_of_origin_deg: { type: number }
        origin: { $ref: "#/components/schemas/GeoPointOut" }
        origin_m: { $ref: "#/components/schemas/PointM" }
        resolution_m: { type: number, exclusiveMinimum: 0 }
    EndpointSummary:
      type: object
      additionalProperties: false
      required: [x, y, x_m, y_m, moved_m]
      description: A start or goal as planned.
      properties:
        x: { type: integer, minimum: 0 }
        y: { type: integer, minimum: 0 }
        x_m: { type: number }
        y_m: { type: number }
        lat: { type: number, minimum: -90, maximum: 90 }
        lon: { type: number, minimum: -180, maximum: 180 }
        moved_m: { type: number, minimum: 0, description: "How far `endpoint_tolerance_m` moved the point to a free cell's centre (0 when it was free)." }
    NoGoInput:
      description: |
        No-go zones: a GeoJSON (RFC 7946) Polygon or MultiPolygon, or a
        FeatureCollection of them, with holes. Positions are `[lon, lat]`
        (WGS-84 degrees) on a georeferenced grid, map-frame metres `[x, y]`
        otherwise; a third number in a position (an altitude) is read
        and dropped. Edges are straight in lon/lat on a georeferenced
        grid (RFC 7946), straight in the map frame otherwise. Every cell
        a zone touches is blocked before planning (the hull keeps its
        clearance from them as from any blocked cell). At most 100 000
        positions, counted as they are read; a ring must not cross
        itself or another, holes lie inside their outer ring, and an
        edge may not span more than 180° of longitude (split a zone
        across the antimeridian, RFC 7946 §3.1.9): else 422 at the ring.
      oneOf:
        - $ref: "#/components/schemas/GeoPolygon"
        - $ref: "#/components/schemas/GeoMultiPolygon"
        - type: object
          additionalProperties: false
          required: [type, features]
          properties:
            type: { const: FeatureCollection }
            features:
              type: array
              items:
                type: object
                additionalProperties: false
                required: [type, geometry]
                properties:
                  type: { const: Feature }
                  geometry:
                    oneOf:
                      - $ref: "#/components/schemas/GeoPolygon"
                      - $ref: "#/components/schemas/GeoMultiPolygon"
                  properties: {}
    GeoPolygon:
      type: object
      additionalProperties: false
      required: [type, coordinates]
      properties:
        type: { const: Polygon }
        coordinates:
          type: array
          minItems: 1
          description: The outer ring, then the holes; each ring four or more positions, its last the same as its first.
          items: { type: array, minItems: 4, items: { type: array, minItems: 2, maxItems: 3, items: { type: number } } }
    GeoMultiPolygon:
      type: object
      additionalProperties: false
      required: [type, coordinates]
      properties:
        type: { const: MultiPolygon }
        coordinates:
          type: array
          items:
            type: array
            minItems: 1
            items: { type: array, minItems: 4, items: { type: array, minItems: 2, maxItems: 3, items: { type: number } } }
    PointM:
      type: object
      additionalProperties: false
      required: [x_m, y_m]
      properties:
        x_m: { type: number }
        y_m: { type: number }
    Cell:
      type: object
      additionalProperties: false
      required: [x, y]
      properties:
        x: { type: integer, minimum: 0 }
        y: { type: integer, minimum: 0 }
    GridInput:
      description: |
        Exactly one of `rows`, `occupancy`, `movingai`, `ros_map` or
        `bathymetry`; any but `bathymetry` (which has its own) may carry a
        `georef`.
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
            georef: { oneOf: [{ $ref: "#/components/schemas/GeorefInput" }, { type: "null" }] }
        - type: object
          additionalProperties: false
          required: [occupancy]
          properties:
            occupancy: { $ref: "#/components/schemas/OccupancyInput" }
            georef: { oneOf: [{ $ref: "#/components/schemas/GeorefInput" }, { type: "null" }] }
        - type: object
          additionalProperties: false
          required: [movingai]
          properties:
            movingai:
              type: string
              description: The text of a MovingAI `.map` file (LF or CRLF).
            georef: { oneOf: [{ $ref: "#/components/schemas/GeorefInput" }, { type: "null" }] }
        - type: object
          additionalProperties: false
          required: [ros_map]
          properties:
            ros_map: { $ref: "#/components/schemas/RosMapInput" }
            georef: { oneOf: [{ $ref: "#/components/schemas/GeorefInput" }, { type: "null" }] }
        - type: object
          additionalProperties: false
          required: [bathymetry]
          properties:
            bathymetry: { $ref: "#/components/schemas/BathymetryInput" }
    RosMapInput:
      type: object
      additionalProperties: false
      required: [yaml, image_base64]
      description: |
        A ROS `map_server` map, read as Nav2's loader reads it: `negate`,
        `occupied_thresh`, `free_thresh`, `mode` (`trinary`, `scale`, `raw`),
        colour and alpha, and the image's top row as the map's highest y.
        `resolution` and `origin` come from the YAML (an origin yaw other
        than 0 is refused); the grid's rows are the image's rows.
      properties:
        yaml: { type: string, description: The YAML text; its `image` key is read but the image comes in `image_base64`. }
        image_base64: { type: string, description: "The PGM (P5 or P2) or PNG image, base64 with padding." }
        occupied_threshold:
          type: [integer, "null"]
          minimum: 1
          maximum: 100
          default: 65
          description: Occupancy values (from Nav2's rules) at or above this are blocked.
        unknown_is_free:
          type: [boolean, "null"]
          default: false
          description: Treat unknown (-1) cells as free; by default they are blocked.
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
    Limits:
      type: object
      additionalProperties: false
      required: [max_grid_cells, max_body_bytes, max_obstacles, max_obstacle_speed_mps, max_track_points, max_update_age_s, max_pending_updates, max_clearance_cells, max_mission_s, max_offline_mission_s, max_ticks, max_sessions, max_messages_per_s, plan_deadline_ms, simulate_deadline_ms]
      properties:
        max_grid_cells: { type: integer, minimum: 1, description: "Largest grid, cells (`--max-grid-cells`)." }
        max_body_bytes: { type: integer, minimum: 1, description: "Largest request body, bytes (`--max-body-bytes`)." }
        max_obstacles: { type: integer, minimum: 0, description: "Most moving obstacles in one simulation or session (`--max-obstacles`)." }
        max_obstacle_speed_mps: { type: number, exclusiveMinimum: 0, description: Fastest moving obstacle, m/s. }
        max_track_points: { type: integer, minimum: 1, description: "Most points of a moving obstacle's `track`." }
        max_update_age_s: { type: number, exclusiveMinimum: 0, description: "Oldest a track update's `at_s` may be, s before the mission's time." }
        max_pending_updates: { type: integer, minimum: 1, description: "Track updates a session holds for its next tick (a paused session's)." }
        max_clearance_cells: { type: number, exclusiveMinimum: 0, description: "Largest hull radius plus safety margin, in cells: `max_clearance_cells · resolution_m` metres on a grid." }
        max_mission_s: { type: number, exclusiveMinimum: 0, description: "Longest live mission (a session's `max_time_s`), s." }
        max_offline_mission_s: { type: number, exclusiveMinimum: 0, description: "Longest offline simulation (`POST /api/v1/simulate`, `max_time_s`), s." }
        max_ticks: { type: number, exclusiveMinimum: 0, description: "Most ticks of one run (`max_time_s / dt_s`)." }
        max_sessions: { type: integer, minimum: 0, description: "Live sessions at once (`--max-sessions`)." }
        max_messages_per_s: { type: integer, minimum: 1, description: "Client messages a session accepts a second (`--max-messages-per-s`)." }
        plan_deadline_ms: { type: integer, minimum: 1, description: "Deadline of a plan request, ms (`--plan-deadline-ms`)." }
        simulate_deadline_ms: { type: integer, minimum: 1, description: "Deadline of an offline simulation, ms (`--simulate-deadline-ms`)." }
    PlannerList:
      type: object
      additionalProperties: false
      required: [planners]
      properties:
        planners:
          type: array
          items:
            type: object
            additionalProperties: false
            required: [name, description, default, optimal, options, refuses]
            properties:
              name: { $ref: "#/components/schemas/PlannerKind" }
              description: { type: string }
              refuses:
                type: array
                description: The common options this planner cannot serve, found by asking it about each one set on its own; a request that sets one for it is refused with 422 and this `detail`.
                items:
                  type: object
                  additionalProperties: false
                  required: [option, when, detail]
                  properties:
                    option: { type: string, description: "The option under `options`, e.g. `vehicle_radius_m` or `objective`." }
                    when: { type: string, description: "When it is refused, in words: `above 0`, `time, in a current`." }
                    detail: { type: string, description: The planner's explanation. }
              options:
                type: array
                items: { type: string }
                description: The options that are this planner's own (under `options`); a request that sets one without running its planner is refused.
              default: { type: boolean, description: Run when a request names no `planners`. }
              optimal: { type: boolean, description: Its raw paths are shortest on the grid's 8-connected moves (for the point robot). }
    PlannerKind:
      type: string
      description: |
        One of the registered planners (the served document, `/openapi.json`,
        lists them in `enum`; `GET /api/v1/planners` describes them).
        `astar`: classic 8-connected A*. `improved_astar`: the paper's
        improved A*. `jps`: Jump Point Search without corner cutting, the
        same optimal lengths as `astar` (a point robot only: with a hull, a
        margin, `clearance_weight` or `allow_corner_cutting` it is refused
        with 422 at that option). `theta_star`: Lazy Theta*, any-angle
        paths between cell centres whose segments keep the hull's clearance
        (smoothed by default; refused with `clearance_weight` or
        `allow_corner_cutting`).
    Heuristic:
      type: string
      enum: [euclidean, octile]
    Options:
      type: object
      additionalProperties: false
      description: |
        Every field optional; `null` means the default. Besides the options
        below, which every planner reads, each planner declares options of
        its own (for example `allow_corner_cutting` of `astar`): the served document,
        `/openapi.json`, adds them here from the planner registry, with
        their types, bounds and defaults. Setting one to other than its
        default without its planner among the planners is refused.
      properties:
        heuristic:
          description: Distance estimate for both planners (default euclidean, as in the paper).
          oneOf:
            - $ref: "#/components/schemas/Heuristic"
            - type: "null"
        smoothing:
          type: [boolean, "null"]
          description: Smooth the path; `null` follows the paper (classic raw, improved smoothed).
        clearance_m:
          type: [number, "null"]
          minimum: 0
          default: 0
          description: |
            Smoothing shortcuts keep at least this distance from blocked cells,
            metres; at most 32 cells (`32 × resolution_m`).
        return_expanded:
          type: [boolean, "null"]
          default: false
          description: Also return each planner's expanded cells (`expanded`), e.g. to draw them.
        vehicle_radius_m:
          type: [number, "null"]
          minimum: 0
          default: 0
          description: |
            Plan for a round hull of this radius, metres (0: the paper's point
            robot). A cell is then traversable when the exact clearance of its
            centre (distance to the nearest blocked cell, the map's edge
            counting as blocked) is at least `vehicle_radius_m +
            safety_margin_m`, and a step when the whole segment between the
            centres keeps it; corner cutting does not apply. Radius plus
            margin at most 32 cells.
        safety_margin_m:
          type: [number, "null"]
          minimum: 0
          default: 0
          description: Clearance kept beyond the hull's radius, metres.
        clearance_weight:
          type: [number, "null"]
          minimum: 0
          maximum: 100
          default: 0
          description: |
            Soft clearance cost (0: off): a step of length `l` costs
            `l·(1 + (p(a) + p(b))/2)`, `p(c) = weight·max(0, 1 − (d(c) −
            required)/clearance_decay_m)` with `d(c)` the clearance of the
            cell's centre. Classic A* stays optimal for this cost.
        clearance_decay_m:
          type: [number, "null"]
          exclusiveMinimum: 0
          default: 1.0
          description: Clearance beyond the required one over which the soft cost falls to zero, metres.
        endpoint_tolerance_m:
          type: [number, "null"]
          minimum: 0
          default: 0
          description: |
            A start or goal on a blocked cell moves to the nearest free cell
            centre within this distance, metres (at most 64 cells); the
            answer's `start`/`goal` say where and how far. 0: such a point
            is refused.
        objective:
          description: |
            What the planners minimise: `distance` (default, the paper's) or
            `time`, the travel time at `cruise_speed_mps` through the water
            in the request's `current`. A step of direction `ê` and length
            `l` then takes `l / s`, `s = c·ê + sqrt(V² − (c×ê)²)` with the
            current `c` the mean of the currents at its two cell centres; a step without a positive
            `s` is impassable. The heuristic is distance / (V + the field's
            fastest current), so classic A* stays optimal. Smoothing takes a
            shortcut only if it is no slower. `jps` refuses `time` in a
            current (it needs uniform step costs).
          oneOf:
            - type: string
              enum: [distance, time]
            - type: "null"
        cruise_speed_mps:
          type: [number, "null"]
          minimum: 0.01
          maximum: 10
          default: 1.0
          description: Speed through the water for `travel_time_s`, `energy_kj` and the time objective, m/s. A simulation's is its vehicle's `max_surge_mps` (refused here).
        hotel_power_w:
          type: [number, "null"]
          minimum: 0
          maximum: 10000
          default: 100
          description: Hotel load of the power model for `energy_kj`, W (a simulation's is `/vehicle/hotel_power_w`, refused here).
        drag_power_w_at_1mps:
          type: [number, "null"]
          minimum: 0
          maximum: 10000
          default: 50
          description: Propulsion power at 1 m/s of the power model, W (scales as speed³; a simulation's is `/vehicle/drag_power_w_at_1mps`, refused here).
    PlanRequest:
      type: object
      additionalProperties: false
      required: [grid, start, goal]
      properties:
        grid: { $ref: "#/components/schemas/GridInput" }
        start: { $ref: "#/components/schemas/EndpointInput" }
        goal: { $ref: "#/components/schemas/EndpointInput" }
        resolution_m:
          type: [number, "null"]
          exclusiveMinimum: 0
          maximum: 1000000
          default: 1.0
          description: Cell side in metres; a ROS map, a bathymetry or a `georef` gives its own, and a different value is refused.
        no_go:
          oneOf:
            - $ref: "#/components/schemas/NoGoInput"
            - type: "null"
        planners:
          type: [array, "null"]
          minItems: 1
          uniqueItems: true
          items: { $ref: "#/components/schemas/PlannerKind" }
          description: Planners to run, in this order (default `[astar, improved_astar]`).
        options: { $ref: "#/components/schemas/Options" }
        current:
          description: The water's motion (default still), for `travel_time_s`, `energy_kj` and `options.objective` `time`.
          oneOf:
            - $ref: "#/components/schemas/CurrentInput"
            - type: "null"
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
        georef: { $ref: "#/components/schemas/GeorefSummary" }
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
        - min_clearance_m
        - travel_time_s
        - energy_kj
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
        min_clearance_m:
          type: [number, "null"]
          minimum: 0
          description: Smallest distance from the returned path to a blocked cell or the map's edge (null without a path).
        travel_time_s:
          type: [number, "null"]
          minimum: 0
          description: Predicted time along `path` at `cruise_speed_mps` through the water, in the current (by the midpoint rule on pieces of at most a cell, or of half the sample spacing of a coarser sampled field); null without a path or where the current is too strong to make headway along some leg.
        energy_kj:
          type: [number, "null"]
          minimum: 0
          description: "Predicted energy of that travel, `(hotel_power_w + drag_power_w_at_1mps · V³) · travel_time_s`, kJ; null as `travel_time_s` is."
    PlanResult:
      type: object
      additionalProperties: false
      required: [planner, found, path, raw_path, metrics]
      properties:
        path_m:
          type: array
          description: "In `/api/v1/plan` answers: the waypoints of `path` (cell centres) in map-frame metres, the ROS map frame for a ROS map, east/north of the south-west corner otherwise."
          items: { $ref: "#/components/schemas/PointM" }
        path_geo:
          type: array
          description: On georeferenced grids, the waypoints of `path` as WGS-84 positions.
          items: { $ref: "#/components/schemas/GeoPointOut" }
        geodesic_length_m: { type: number, minimum: 0, description: "On georeferenced grids: the path's length on the WGS-84 ellipsoid (the sum of its legs' geodesics)." }
        great_circle_m: { type: number, minimum: 0, description: "On georeferenced grids: the geodesic distance from start to goal, which no path beats." }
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
        expanded:
          type: array
          description: The cells the search expanded (with `options.return_expanded`; the last pass when improved A* fell back to eight directions).
          items: { $ref: "#/components/schemas/Cell" }
        no_path: { $ref: "#/components/schemas/NoPath" }
    NoPath:
      type: object
      additionalProperties: false
      description: Why nothing was found (only with `found` false).
      required: [reason, required_clearance_m, best_clearance_m, narrowest, detail]
      properties:
        reason:
          type: string
          enum: [unreachable, too_narrow, current_too_strong]
          description: "`unreachable`: not even a point gets from start to goal; `too_narrow`: a point does, but every route is narrower than the hull needs; `current_too_strong`: the hull fits, but minimising time no route makes headway against the current at the cruise speed (a simulation planned for distance is checked so too when its route has a leg without headway; when some route makes headway, that route is flown instead, announced by a `replanned` event at t = 0)."
        required_clearance_m: { type: number, minimum: 0, description: The hull's radius plus the safety margin. }
        best_clearance_m:
          type: [number, "null"]
          minimum: 0
          description: Clearance of the widest point route (the largest any route keeps along its whole length); null when unreachable.
        narrowest:
          description: Where that widest route is narrowest.
          oneOf: [{ $ref: "#/components/schemas/Cell" }, { type: "null" }]
        detail: { type: string }
    PlanResponse:
      type: object
      additionalProperties: false
      required: [grid, start, goal, results]
      properties:
        grid: { $ref: "#/components/schemas/GridSummary" }
        start: { $ref: "#/components/schemas/EndpointSummary" }
        goal: { $ref: "#/components/schemas/EndpointSummary" }
        results:
          type: array
          items: { $ref: "#/components/schemas/PlanResult" }
    CurrentVelocity:
      description: |
        m/s: `{x, y}` in the grid frame (x along the columns, y down the
        rows), or on a georeferenced grid `{east, north}` (then x = east,
        y = −north). Each component within ±5 m/s, the speed at most 5 m/s.
      oneOf:
        - type: object
          additionalProperties: false
          required: [x, y]
          properties:
            x: { type: number, minimum: -5, maximum: 5 }
            y: { type: number, minimum: -5, maximum: 5 }
        - type: object
          additionalProperties: false
          required: [east, north]
          properties:
            east: { type: number, minimum: -5, maximum: 5 }
            north: { type: number, minimum: -5, maximum: 5 }
    CurrentInput:
      description: |
        A current field, exactly one form. The vehicle's velocity over
        ground is its velocity through the water plus the current where it
        is; its limits stay relative to the water. The fastest current
        accepted is 5 m/s (the fastest ocean currents run at 2–3 m/s).
      oneOf:
        - type: object
          additionalProperties: false
          required: [uniform]
          properties:
            uniform: { $ref: "#/components/schemas/CurrentVelocity" }
        - type: object
          additionalProperties: false
          required: [grid]
          properties:
            grid:
              type: object
              additionalProperties: false
              required: [width, height, resolution_m]
              description: |
                Samples at the centres of `width × height` cells of
                `resolution_m` from the map's first corner, row-major,
                interpolated bilinearly (beyond the outer centres, the edge
                value). `x` and `y`, or `east` and `north`, each `width ×
                height` values. The field must cover the map.
              properties:
                width: { type: integer, minimum: 1, maximum: 1048576 }
                height: { type: integer, minimum: 1, maximum: 1048576 }
                resolution_m: { type: number, exclusiveMinimum: 0, maximum: 1000000 }
                x: { type: array, items: { type: number, minimum: -5, maximum: 5 } }
                y: { type: array, items: { type: number, minimum: -5, maximum: 5 } }
                east: { type: array, items: { type: number, minimum: -5, maximum: 5 } }
                north: { type: array, items: { type: number, minimum: -5, maximum: 5 } }
        - type: object
          additionalProperties: false
          required: [vortex]
          properties:
            vortex:
              type: object
              additionalProperties: false
              required: [center_m, max_speed_mps, core_radius_m]
              description: "A Rankine vortex: speed `max_speed_mps · r / core_radius_m` inside the core, `max_speed_mps · core_radius_m / r` outside."
              properties:
                center_m: { $ref: "#/components/schemas/Xy" }
                max_speed_mps: { type: number, minimum: 0, maximum: 5 }
                core_radius_m: { type: number, exclusiveMinimum: 0, maximum: 1000000000 }
                clockwise: { type: [boolean, "null"], default: true, description: Clockwise as drawn (row 0 at the top). }
    DecodedGrid:
      type: object
      additionalProperties: false
      required: [width, height, obstacle_rate, rows, resolution_m, origin_m]
      properties:
        width: { type: integer, minimum: 1 }
        height: { type: integer, minimum: 1 }
        obstacle_rate: { type: number, minimum: 0, maximum: 1 }
        rows:
          type: array
          description: "`.` free, `@` blocked; row 0 is the northern edge."
          items: { type: string }
        resolution_m: { type: number, exclusiveMinimum: 0 }
        origin_m: { $ref: "#/components/schemas/PointM" }
        georef: { $ref: "#/components/schemas/GeorefSummary" }
        lattice:
          type: object
          additionalProperties: false
          required: [step_cells, columns, rows, lat, lon]
          description: Positions of cell corners every `step_cells` cells (and the far edges), row-major from the north-west corner.
          properties:
            step_cells: { type: integer, minimum: 1 }
            columns: { type: integer, minimum: 2 }
            rows: { type: integer, minimum: 2 }
            lat: { type: array, items: { type: number } }
            lon: { type: array, items: { type: number } }
        depth_m:
          type: array
          description: A bathymetry's depth at each cell's centre, row-major, metres (negative on land, null without data).
          items: { type: [number, "null"] }
        hull_band:
          type: object
          additionalProperties: false
          required: [clearance_m, samples_per_cell, rows]
          description: |
            With `clearance_m`: where the hull's centre may not go, the points
            of free cells nearer than the clearance to a blocked cell or the
            map's edge, sampled exactly at the centres of
            `samples_per_cell`² points a cell (up to 8 a side, about a
            million samples in all). The planners' cells are those whose
            centre lies outside it.
          properties:
            clearance_m: { type: number, minimum: 0 }
            samples_per_cell: { type: integer, minimum: 1, maximum: 8 }
            rows:
              type: array
              description: "`height × samples_per_cell` rows of `width × samples_per_cell` samples, row 0 at the northern edge: `o` in the band, `@` in a blocked cell, `.` clear."
              items: { type: string }
    QgcPlan:
      type: object
      required: [fileType, version, groundStation, mission, geoFence, rallyPoints]
      description: A QGroundControl `.plan` file (version 1, mission version 2) for ArduSub.
      properties:
        fileType: { type: string, enum: [Plan] }
        version: { type: integer, enum: [1] }
        groundStation: { type: string }
        geoFence: { type: object }
        rallyPoints: { type: object }
        mission:
          type: object
          required: [version, firmwareType, vehicleType, plannedHomePosition, items]
          properties:
            version: { type: integer, enum: [2] }
            firmwareType: { type: integer, description: "3: ArduPilot." }
            vehicleType: { type: integer, description: "12: a submarine." }
            cruiseSpeed: { type: number }
            hoverSpeed: { type: number }
            plannedHomePosition: { type: array, minItems: 3, maxItems: 3, items: { type: number } }
            items:
              type: array
              items:
                type: object
                required: [type, command, frame, params, doJumpId, autoContinue]
                properties:
                  type: { type: string, enum: [SimpleItem] }
                  command: { type: integer, enum: [16] }
                  frame: { type: integer, enum: [3] }
                  doJumpId: { type: integer, minimum: 1 }
                  autoContinue: { type: boolean }
                  params: { type: array, minItems: 7, maxItems: 7 }
                  Altitude: { type: number }
                  AltitudeMode: { type: integer }
                  AMSLAltAboveTerrain: { type: "null" }
    PlanGeoJson:
      type: object
      additionalProperties: false
      required: [type, features]
      description: An RFC 7946 FeatureCollection, one Feature per planner in request order.
      properties:
        type: { type: string, enum: [FeatureCollection] }
        features:
          type: array
          items:
            type: object
            additionalProperties: false
            required: [type, geometry, properties]
            properties:
              type: { type: string, enum: [Feature] }
              geometry:
                description: The path as a LineString of `[lon, lat]` (a Point when start and goal share a cell; null without a path).
                oneOf:
                  - type: object
                    additionalProperties: false
                    required: [type, coordinates]
                    properties:
                      type: { type: string, enum: [LineString] }
                      coordinates:
                        type: array
                        minItems: 2
                        items: { $ref: "#/components/schemas/LonLat" }
                  - type: object
                    additionalProperties: false
                    required: [type, coordinates]
                    properties:
                      type: { type: string, enum: [Point] }
                      coordinates: { $ref: "#/components/schemas/LonLat" }
                  - type: "null"
              properties:
                type: object
                additionalProperties: false
                required: [planner, found, metrics]
                properties:
                  planner: { $ref: "#/components/schemas/PlannerKind" }
                  found: { type: boolean }
                  metrics: { $ref: "#/components/schemas/Metrics" }
                  geodesic_length_m: { type: number, minimum: 0 }
                  great_circle_m: { type: number, minimum: 0 }
                  no_path: { $ref: "#/components/schemas/NoPath" }
    LonLat:
      type: array
      description: "`[lon, lat]`, WGS-84 degrees (RFC 7946)."
      minItems: 2
      maxItems: 2
      items: { type: number }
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
      required: [type, title, status, detail, request_id]
      additionalProperties: false
      properties:
        request_id:
          type: string
          description: The request's id, also in the `X-Request-Id` response header (a client's own id is kept when it is at most 64 letters, digits or `-_.:`). Quote it when reporting a problem.
        type:
          type: string
          description: "`urn:auv-planner:problem:<kind>`; the kinds are listed in the README."
        title: { type: string }
        status: { type: integer, minimum: 400, maximum: 599 }
        detail: { type: string, description: What went wrong and what to fix. }
        pointer:
          type: string
          description: JSON pointer (RFC 6901) to the offending field of the request body ("" = the whole document).
