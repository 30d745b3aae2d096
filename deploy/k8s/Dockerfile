# syntax=docker/dockerfile:1
# The maglev binary with the shipped scenarios and parameter sets, for the
# Kubernetes sweep (deploy/k8s/*.yaml). Build from the repository root:
#
#   docker build -f deploy/k8s/Dockerfile -t maglev:0.1.0 .
#
# The build stage is the official Rust image at the workspace's
# rust-version; the release build of rerun + rapier + clarabel takes about
# 18 minutes on 2 cores (the cache mounts keep it for the next build).

FROM rust:1.95-bookworm AS build
WORKDIR /src
COPY . .
RUN --mount=type=cache,target=/usr/local/cargo/registry \
    --mount=type=cache,target=/src/target \
    cargo build --release --locked --bin maglev \
    && cp target/release/maglev /usr/local/bin/maglev

# The binary needs glibc only (ldd: libc, libm, libgcc_s).
FROM debian:bookworm-slim
COPY --from=build /usr/local/bin/maglev /usr/local/bin/maglev
COPY scenarios /opt/maglev/scenarios
COPY assets /opt/maglev/assets
WORKDIR /opt/maglev
# Any unprivileged user; the results volume must be writable by it.
USER 65532:65532
ENTRYPOINT ["maglev"]
CMD ["--help"]
