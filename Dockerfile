# auv-planner: a static musl binary in an empty image.
#
#   docker build -t auv-planner .
#   docker run --rm -p 8080:8080 -e AUV_PLANNER_TOKEN=... auv-planner
#
# The runtime image holds one file, /auv-planner (the viewer's assets are
# embedded in it), runs as an unprivileged user, listens on 0.0.0.0:8080 and
# probes itself with `auv-planner probe` (no shell or curl in the image).

FROM rust:1.95-bookworm AS build
RUN rustup target add x86_64-unknown-linux-musl
WORKDIR /src
COPY Cargo.toml Cargo.lock ./
COPY src ./src
COPY static ./static
# The manifest names the benches; cargo wants their files to exist.
COPY benches ./benches
ENV CARGO_PROFILE_RELEASE_DEBUG=false \
    CARGO_PROFILE_RELEASE_STRIP=true
RUN cargo build --release --locked --target x86_64-unknown-linux-musl \
    && cp target/x86_64-unknown-linux-musl/release/auv-planner /auv-planner

FROM scratch AS runtime
COPY --from=build --chown=65532:65532 /auv-planner /auv-planner
USER 65532:65532
ENV AUV_PLANNER_ADDR=0.0.0.0:8080
EXPOSE 8080
STOPSIGNAL SIGTERM
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
    CMD ["/auv-planner", "probe"]
ENTRYPOINT ["/auv-planner"]
CMD ["serve"]
