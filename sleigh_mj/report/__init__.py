"""The paper's figures and their report: the runner (:mod:`.figures`), the helpers the
figure scripts in ``analysis/`` use (:mod:`.figkit`) and the report as one HTML page
(:mod:`.html`)."""

__all__: list[str] = []
