# The DecARt explorer: `docker build -t decart . && docker run --rm -p 8000:8000 -p 8001:8001 decart`
# then open http://localhost:8000/ (the page on 8000 embeds the 3D scene served on 8001).
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 PYTHONUNBUFFERED=1 PIP_NO_CACHE_DIR=1
WORKDIR /opt/decart
COPY pyproject.toml README.md ./
COPY decart_kin ./decart_kin
COPY app ./app
COPY urdf ./urdf
RUN pip install . && useradd --create-home decart
USER decart

EXPOSE 8000 8001
# 0.0.0.0 inside the container only; publish the ports to 127.0.0.1 on the host to keep it private.
CMD ["decart", "serve", "--host", "0.0.0.0", "--port", "8000", "--viser-port", "8001"]
