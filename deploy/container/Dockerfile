# syntax=docker/dockerfile:1
# edgegrasp-server image (CPU; Debian's LibTorch). Multi-stage: the build stage compiles the
# server and makes the .deb packages with CPack; the runtime stage installs those packages, so
# the image holds exactly what `apt-get install ./edgegrasp-server_*.deb` puts on a host
# (binary, config, models) and apt resolves the shared-library Depends dpkg-shlibdeps wrote.
#
#   docker build -f deploy/container/Dockerfile -t edgegrasp/server:0.1.0 .
#   (context = the repository root; .dockerignore there should leave out build/ and .git/)
# The PKI is not in the image: mount it at /etc/edgegrasp/pki (deploy/kubernetes.yaml uses a
# Secret). The kubelet's probes use --probe-host 0.0.0.0 --probe-port 9465.

ARG DEBIAN_RELEASE=bookworm

FROM debian:${DEBIAN_RELEASE}-slim AS build
ENV DEBIAN_FRONTEND=noninteractive
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      build-essential cmake ninja-build pkg-config ccache file dpkg-dev \
      libboost-dev libboost-system-dev libssl-dev libspdlog-dev libfmt-dev libcli11-dev \
      libopencv-dev libtorch-dev libxnnpack-dev libpthreadpool-dev nlohmann-json3-dev \
      libeigen3-dev libturbojpeg0-dev libtcmalloc-minimal4 \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY CMakeLists.txt CMakePresets.json ./
COPY cmake/ cmake/
COPY toolchains/ toolchains/
COPY protocol/ protocol/
COPY entropy/ entropy/
COPY hal/ hal/
COPY tls/ tls/
COPY link/ link/
COPY edge_fw/ edge_fw/
COPY server/ server/
COPY demo/ demo/
COPY models/ models/
COPY deploy/ deploy/
RUN cmake --preset release -B /build -DEDGEGRASP_DEVELOPER_MODE=OFF \
      -DCMAKE_C_COMPILER_LAUNCHER= -DCMAKE_CXX_COMPILER_LAUNCHER= \
 && cmake --build /build --target edgegrasp-server edgegrasp-edge edgegrasp-gripper-sim \
      edgegrasp-gripper-ctl \
 && cd /build && cpack -G DEB \
 && mkdir /debs && cp /build/edgegrasp-server_*.deb /build/edgegrasp-models-*.deb /debs/

FROM debian:${DEBIAN_RELEASE}-slim AS runtime
ENV DEBIAN_FRONTEND=noninteractive
COPY --from=build /debs/ /tmp/debs/
RUN apt-get update \
 && apt-get install -y --no-install-recommends /tmp/debs/*.deb \
 && rm -rf /var/lib/apt/lists/* /tmp/debs
# The same uid as deploy/kubernetes.yaml's runAsUser (no passwd entry needed).
USER 65532:65532
EXPOSE 7443 9465
ENTRYPOINT ["/usr/bin/edgegrasp-server"]
CMD ["--config", "/etc/edgegrasp/edgegrasp-server.conf", "--probe-host", "0.0.0.0", "--probe-port", "9465"]
