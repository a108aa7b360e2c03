# A team of three robots, one container each, on a user-defined network of their own (internal: no
# route out of it). Each container gets its robot config and the team's Cyclone XML: interface eth0,
# multicast off, the three service names as unicast peers (Docker's DNS resolves them). The health
# check asks the robot's own daemon for its stats through rmxctl.
#   docker compose -f docker/compose.yaml up --build
#   docker compose -f docker/compose.yaml exec robot-b rmxctl --domain 30 --robot robot-b watch
name: rmx-team

x-robot: &robot
  build:
    context: ..
    dockerfile: docker/Dockerfile
  image: rmx:latest
  networks: [team]
  environment:
    CYCLONEDDS_URI: file:///etc/rmx/cyclonedds.xml
  restart: on-failure
  stop_signal: SIGTERM
  stop_grace_period: 15s
  command: ["--config", "/etc/rmx/robot.json"]

services:
  robot-a:
    <<: *robot
    hostname: robot-a
    volumes:
      - ./team/robot-a.json:/etc/rmx/robot.json:ro
      - ./team/cyclonedds.xml:/etc/rmx/cyclonedds.xml:ro
      - robot-a-store:/var/lib/rmx
    healthcheck:
      test: ["CMD", "rmxctl", "--domain", "30", "--robot", "robot-a", "--timeout", "5", "stats"]
      interval: 10s
      timeout: 8s
      start_period: 15s
      retries: 3
  robot-b:
    <<: *robot
    hostname: robot-b
    volumes:
      - ./team/robot-b.json:/etc/rmx/robot.json:ro
      - ./team/cyclonedds.xml:/etc/rmx/cyclonedds.xml:ro
      - robot-b-store:/var/lib/rmx
    healthcheck:
      test: ["CMD", "rmxctl", "--domain", "30", "--robot", "robot-b", "--timeout", "5", "stats"]
      interval: 10s
      timeout: 8s
      start_period: 15s
      retries: 3
  robot-c:
    <<: *robot
    hostname: robot-c
    volumes:
      - ./team/robot-c.json:/etc/rmx/robot.json:ro
      - ./team/cyclonedds.xml:/etc/rmx/cyclonedds.xml:ro
      - robot-c-store:/var/lib/rmx
    healthcheck:
      test: ["CMD", "rmxctl", "--domain", "30", "--robot", "robot-c", "--timeout", "5", "stats"]
      interval: 10s
      timeout: 8s
      start_period: 15s
      retries: 3

networks:
  team:
    driver: bridge
    internal: true

volumes:
  robot-a-store:
  robot-b-store:
  robot-c-store:
