# auv-planner on Kubernetes: a Deployment and a Service.
#
#   kubectl create secret generic auv-planner --from-literal=token="$(openssl rand -hex 24)"
#   kubectl apply -f deploy/kubernetes.yaml
#
# REST planning is stateless: any replica answers any request, so the
# Deployment scales out behind the Service (or any load balancer). A live
# WebSocket session lives in one replica's memory: the connection stays on
# that pod for its lifetime, and an ingress or load balancer in front must
# keep a session's upgrade request and its socket on one backend (sticky
# routing; ClientIP affinity below does it for the Service itself). When a
# pod is stopped, its sessions get their summary and a close frame (1001)
# within the drain timeout, and clients start a new session elsewhere.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: auv-planner
  labels: { app.kubernetes.io/name: auv-planner }
spec:
  replicas: 2
  selector:
    matchLabels: { app.kubernetes.io/name: auv-planner }
  template:
    metadata:
      labels: { app.kubernetes.io/name: auv-planner }
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "8080"
        prometheus.io/path: /metrics
    spec:
      # Longer than the drain timeout, so that SIGTERM's drain can finish.
      terminationGracePeriodSeconds: 20
      securityContext:
        runAsNonRoot: true
        runAsUser: 65532
        runAsGroup: 65532
        seccompProfile: { type: RuntimeDefault }
      containers:
        - name: auv-planner
          image: auv-planner:0.1.0
          args: ["serve"]
          ports:
            - { name: http, containerPort: 8080 }
          env:
            - { name: AUV_PLANNER_ADDR, value: "0.0.0.0:8080" }
            - { name: AUV_PLANNER_LOG_FORMAT, value: json }
            - { name: AUV_PLANNER_DRAIN_TIMEOUT_MS, value: "15000" }
            # One compute thread per CPU of the limit below.
            - { name: AUV_PLANNER_MAX_CONCURRENT_PLANS, value: "2" }
            - { name: AUV_PLANNER_MAX_SESSIONS, value: "500" }
            # What all missions together may hold (each reserves its bound:
            # 40 bytes a cell, 160 MiB for a 2048² map); with two plans at
            # once and the answers being written this stays within 1Gi.
            - { name: AUV_PLANNER_SESSION_MEMORY_BYTES, value: "402653184" }
            # Sessions count as connections; keep under the container's ulimit -n.
            - { name: AUV_PLANNER_MAX_CONNECTIONS, value: "1024" }
            - name: AUV_PLANNER_TOKEN
              valueFrom:
                secretKeyRef: { name: auv-planner, key: token }
          resources:
            # 2 CPUs hold about 6000 small plans/s or 1000 sessions; a
            # session on a small map takes 130-190 KiB, a 2048² plan about
            # 60 MB while it runs.
            requests: { cpu: "1", memory: 256Mi }
            limits: { cpu: "2", memory: 1Gi }
          livenessProbe:
            httpGet: { path: /healthz, port: http }
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          readinessProbe:
            httpGet: { path: /readyz, port: http }
            periodSeconds: 5
            timeoutSeconds: 3
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: { drop: ["ALL"] }
---
apiVersion: v1
kind: Service
metadata:
  name: auv-planner
  labels: { app.kubernetes.io/name: auv-planner }
spec:
  selector: { app.kubernetes.io/name: auv-planner }
  ports:
    - { name: http, port: 80, targetPort: http }
  # WebSocket sessions stay with one pod (see the note at the top).
  sessionAffinity: ClientIP
