# The DecARt explorer: `docker build -t decart . && docker run --rm -p 127.0.0.1:8000:8000 decart`
# then open the address it prints (the page, the API and the 3D scene's relayed websocket are all on 8000;
# viser itself listens inside the container on 127.0.0.1, on a port browsers refuse to open).
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 PYTHONUNBUFFERED=1 PIP_NO_CACHE_DIR=1
WORKDIR /opt/decart
COPY pyproject.toml README.md ./
COPY decart_kin ./decart_kin
COPY app ./app
COPY urdf ./urdf
# The pinocchio, coal and proxsuite wheels link the system OpenMP runtime (libgomp.so.1), which a slim
# image lacks: without it `decart serve` dies at start-up with an ImportError.
RUN apt-get update -qq && apt-get install -y -qq --no-install-recommends libgomp1 >/dev/null \
 && rm -rf /var/lib/apt/lists/*
RUN pip install . && useradd --create-home decart
USER decart

EXPOSE 8000
# 0.0.0.0 inside the container only; publish the ports to 127.0.0.1 on the host to keep it private.
CMD ["decart", "serve", "--host", "0.0.0.0", "--port", "8000"]
