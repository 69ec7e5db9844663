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
          args: ["--config", "/etc/edgegrasp/edgegrasp-server.conf", "--metrics-host", "0.0.0.0"]
          ports:
            - {name: robots, containerPort: 7443}
            - {name: metrics, containerPort: 9464}
          readinessProbe:
            httpGet: {path: /readyz, port: metrics}
            periodSeconds: 2
          livenessProbe:
            httpGet: {path: /healthz, port: metrics}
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
