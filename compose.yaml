# Several explorer containers behind nginx (docs/hosting.md, "Scaling out").
#
#   docker compose up --build --scale explorer=3      # then open http://localhost:8080/app
#
# nginx resolves the service name "explorer" to every replica; a cookie keeps each visitor
# on one replica (a Bokeh session lives in one process), see deploy/nginx.conf.template.
services:
  explorer:
    build: .
    image: segcore-explorer
    deploy:
      replicas: 2
    environment:
      # the browsers reach the replicas through nginx on localhost:8080
      BOKEH_ALLOW_WS_ORIGIN: "localhost:8080"
      SEGCORE_EXPLORER_MAX_SESSIONS: "30"
    expose:
      - "5006"
    restart: unless-stopped

  proxy:
    image: nginx:stable
    depends_on:
      - explorer
    ports:
      - "8080:8080"
    volumes:
      - ./deploy/nginx-compose.conf:/etc/nginx/nginx.conf:ro
    restart: unless-stopped
