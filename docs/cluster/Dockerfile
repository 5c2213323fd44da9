# The image the Kubernetes manifests run: the release binary with the
# bundled scenarios and worlds. Build from the repository's root:
#   docker build -f docs/cluster/Dockerfile -t cowcatcher:latest .
FROM rust:1-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --locked --bin cowcatcher

FROM debian:bookworm-slim
COPY --from=build /src/target/release/cowcatcher /usr/local/bin/cowcatcher
COPY scenarios /opt/cowcatcher/scenarios
COPY worlds /opt/cowcatcher/worlds
WORKDIR /opt/cowcatcher
