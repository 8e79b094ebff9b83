#!/usr/bin/env bash
# Builds the runtime image of the Dockerfile from a locally built static
# binary (base images cannot be pulled here, so the build stage is replaced
# by `cargo build --target x86_64-unknown-linux-musl`), then checks it: the
# image's configuration, `/auv-planner probe` and `/healthz`, and one plan
# answered by the server running inside the image. Needs buildah and curl.
set -euo pipefail
cd "$(dirname "$0")/.."

image=localhost/auv-planner:check
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
ctx=$(mktemp -d)
ctr=""
server=""
cleanup() {
    # SIGTERM to the server inside: it drains and exits 0, and so does `buildah run`.
    pkill -TERM -f "^/auv-planner serve --addr 127.0.0.1:$port" 2>/dev/null || true
    [ -n "$server" ] && wait "$server" 2>/dev/null || true
    [ -n "$ctr" ] && buildah rm "$ctr" >/dev/null 2>&1 || true
    buildah rmi "$image" >/dev/null 2>&1 || true
    rm -rf "$ctx"
}
trap cleanup EXIT

rustup target add x86_64-unknown-linux-musl >/dev/null 2>&1 || true
# The release profile as it is, stripped on the way into the image as the
# Dockerfile's build stage strips it.
cargo build --release --locked --target x86_64-unknown-linux-musl
strip -o "$ctx/auv-planner" target/x86_64-unknown-linux-musl/release/auv-planner
file "$ctx/auv-planner" | grep -q "static" || { echo "the binary is not static" >&2; exit 1; }

# The Dockerfile's runtime stage, with the binary taken from the context.
copy='COPY --from=build --chown=65532:65532 /auv-planner /auv-planner'
grep -qxF "$copy" Dockerfile || { echo "Dockerfile: expected the line: $copy" >&2; exit 1; }
sed -n '/^FROM scratch AS runtime$/,$p' Dockerfile \
    | sed "s|^COPY --from=build --chown=65532:65532 /auv-planner /auv-planner\$|COPY --chown=65532:65532 auv-planner /auv-planner|" \
    > "$ctx/Containerfile"
buildah bud --quiet --isolation chroot --format docker -t "$image" -f "$ctx/Containerfile" "$ctx" >/dev/null

buildah inspect --type image "$image" | python3 -c '
import json, sys
c = json.load(sys.stdin)["Docker"]["config"]
assert c["User"] == "65532:65532", c["User"]
assert "AUV_PLANNER_ADDR=0.0.0.0:8080" in c["Env"], c["Env"]
assert c["StopSignal"] == "SIGTERM", c.get("StopSignal")
assert c["Entrypoint"] == ["/auv-planner"] and c["Cmd"] == ["serve"], (c["Entrypoint"], c["Cmd"])
assert c["Healthcheck"]["Test"] == ["CMD", "/auv-planner", "probe"], c.get("Healthcheck")
assert "8080/tcp" in c["ExposedPorts"], c.get("ExposedPorts")
print("image config: user 65532, 0.0.0.0:8080, SIGTERM, health check, entrypoint: ok")
'

ctr=$(buildah from "$image")
buildah run --isolation chroot "$ctr" -- /auv-planner serve --addr "127.0.0.1:$port" &
server=$!
for _ in $(seq 1 100); do
    curl -fsS "http://127.0.0.1:$port/healthz" >/dev/null 2>&1 && break
    sleep 0.1
done
curl -fsS "http://127.0.0.1:$port/healthz" | grep -q '"ok"'
buildah run --isolation chroot --env "AUV_PLANNER_ADDR=0.0.0.0:$port" "$ctr" -- /auv-planner probe
answer=$(curl -fsS "http://127.0.0.1:$port/api/v1/plan" -H 'content-type: application/json' \
    -d '{"grid": {"rows": ["....@", "....."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 4, "y": 1}}')
echo "$answer" | python3 -c '
import json, sys
r = json.load(sys.stdin)["results"]
assert [x["planner"] for x in r] == ["astar", "improved_astar"] and all(x["found"] for x in r), r
assert r[1]["path"] == [{"x": 0, "y": 0}, {"x": 4, "y": 1}], r[1]["path"]
print("inside the image: /healthz, probe and a plan: ok")
'
