# One edgegrasp-server per pod; the PKI comes from a Secret, models from the image.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: edgegrasp-server
spec:
  replicas: 2
  selector:
    matchLabels: {app: edgegrasp-server}
  template:
    metadata:
      labels: {app: edgegrasp-server}
    spec:
      terminationGracePeriodSeconds: 20   # SIGTERM drains in-flight frames first
      containers:
        - name: server
          image: edgegrasp/server:0.1.0
          # /metrics stays on the pod's loopback (the config's metrics-host = 127.0.0.1): it is
          # unauthenticated and its labels name every device. The kubelet's probes get a listener
          # of their own that serves only /healthz and /readyz (no device data) on the pod IP.
          args: ["--config", "/etc/edgegrasp/edgegrasp-server.conf",
                 "--probe-host", "0.0.0.0", "--probe-port", "9465"]
          ports:
            - {name: robots, containerPort: 7443}
            - {name: probes, containerPort: 9465}
          readinessProbe:
            httpGet: {path: /readyz, port: probes}
            periodSeconds: 2
          livenessProbe:
            httpGet: {path: /healthz, port: probes}
            periodSeconds: 10
          resources:
            requests: {cpu: "2", memory: 1Gi}
            limits: {memory: 4Gi}
          volumeMounts:
            - {name: pki, mountPath: /etc/edgegrasp/pki, readOnly: true}
      volumes:
        - name: pki
          secret: {secretName: edgegrasp-pki}
---
apiVersion: v1
kind: Service
metadata:
  name: edgegrasp-server
spec:
  selector: {app: edgegrasp-server}
  ports:
    - {name: robots, port: 7443, targetPort: robots}
---
# Only the robots' port is reachable from other pods; the probe port is for the kubelet and a
# balancer's health checks, which come from the node.
apiVersion: networking.k8s.io/v1
kind: NetworkPolicy
metadata:
  name: edgegrasp-server
spec:
  podSelector:
    matchLabels: {app: edgegrasp-server}
  policyTypes: [Ingress]
  ingress:
    - ports:
        - {protocol: TCP, port: 7443}
