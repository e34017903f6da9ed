# Several stateless replicas of the service behind nginx (round robin, health-checked).
#   SYMBOLINK_RELOAD_TOKEN=... docker compose -f docker/compose.yaml up --build
#   curl -s localhost:8080/readyz
# Each replica holds its own knowledge-base snapshot; with the ontology mounted and watched,
# a Protégé save reloads every replica (a broken save is refused and the old snapshot serves on).
name: symbolink

services:
  api:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: symbolink:0.1.0
    command: ["symbolink", "serve", "--host", "0.0.0.0", "--port", "8000", "--workers", "1"]
    environment:
      SYMBOLINK_ONTOLOGY: /ontology/symbolink.owl
      SYMBOLINK_WATCH: "true"
      SYMBOLINK_RELOAD_TOKEN: ${SYMBOLINK_RELOAD_TOKEN:-}
      SYMBOLINK_MAX_CONCURRENT_EXECUTIONS: "1"
    volumes:
      # The ontology to serve, editable on the host (read-only in the container).
      - ../ontologies:/ontology:ro
    expose:
      - "8000"
    deploy:
      replicas: 3
      resources:
        limits:
          cpus: "1.0"
          memory: 1g
    restart: unless-stopped
    # The image's HEALTHCHECK polls /readyz; nginx waits for healthy replicas.

  proxy:
    image: nginx:1.28-alpine
    depends_on:
      api:
        condition: service_healthy
    ports:
      - "127.0.0.1:8080:8080"
    volumes:
      - ./nginx.conf:/etc/nginx/nginx.conf:ro
    restart: unless-stopped
