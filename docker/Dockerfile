# syntax=docker/dockerfile:1
# symbolink HTTP service.   Build from the repository root:
#   docker build -f docker/Dockerfile -t symbolink:0.1.0 .
# or `docker compose -f docker/compose.yaml up --build` for several replicas behind nginx.

# ---- studio: the web page (docs/studio.md), built with npm from the pinned lockfile ------------
FROM node:20-bookworm-slim AS studio
WORKDIR /src
COPY studio/package.json studio/package-lock.json studio/
RUN cd studio && npm ci --no-audit --no-fund
COPY studio/ studio/
COPY examples/ examples/
COPY controller/scenes/ controller/scenes/
RUN cd studio && npm run build

# ---- build: wheels of the project and of every dependency --------------------------------------
FROM python:3.11-slim-bookworm AS build

# A compiler for dependencies that ship no wheel for this platform (owlready2's optional C part).
# Debian's versions are not pinned: bookworm's security updates replace them (DL3008).
# hadolint ignore=DL3008
RUN apt-get update \
 && apt-get install -y --no-install-recommends build-essential \
 && rm -rf /var/lib/apt/lists/*

WORKDIR /src
COPY . .
COPY --from=studio /src/service/studio_static/ service/studio_static/
RUN pip wheel --no-cache-dir --wheel-dir /wheels .

# ---- runtime: slim Python, a Java runtime for the HermiT reasoner, a non-root user ------------
FROM python:3.11-slim-bookworm

# HermiT (bundled with owlready2) runs on Java; nothing else is needed at run time.
# hadolint ignore=DL3008
RUN apt-get update \
 && apt-get install -y --no-install-recommends default-jre-headless \
 && rm -rf /var/lib/apt/lists/*

RUN groupadd --system --gid 10001 symbolink \
 && useradd --system --uid 10001 --gid symbolink --home-dir /home/symbolink --create-home \
      --shell /usr/sbin/nologin symbolink

# The wheels are bind-mounted from the build stage, so they take no layer in this image.
RUN --mount=type=bind,from=build,source=/wheels,target=/wheels \
    pip install --no-cache-dir --no-index --find-links=/wheels /wheels/symbolink-*.whl

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    SYMBOLINK_CACHE_DIR=/home/symbolink/.cache/symbolink \
    NUMBA_CACHE_DIR=/home/symbolink/.cache/numba

# Numeric, so that Kubernetes' runAsNonRoot can verify it.
USER 10001:10001
WORKDIR /home/symbolink

# Reason on the bundled ontology once at build time (into $SYMBOLINK_CACHE_DIR): replicas start
# from the compiled snapshot in about a second.
RUN python -c "from symbolink.kb import load_knowledge; print(load_knowledge().digest)"
# Compile the control cycle's numba kernels once (into $NUMBA_CACHE_DIR; 15-30 s): execution
# workers then load them in well under a second.
RUN python -c "from symbolink.controller import warm_up; warm_up()"

EXPOSE 8000

# Ready = a knowledge base is serving (503 while loading). Python, since slim has no curl.
HEALTHCHECK --interval=10s --timeout=3s --start-period=60s --retries=3 \
  CMD ["python", "-c", "import sys, urllib.request as u; sys.exit(0 if u.urlopen('http://127.0.0.1:8000/readyz', timeout=2).status == 200 else 1)"]

CMD ["symbolink", "serve", "--host", "0.0.0.0", "--port", "8000"]
