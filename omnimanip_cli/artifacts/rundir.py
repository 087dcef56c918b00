"""The run directory: where every stage's artifacts live (see DESIGN.md, artifact contract v1)."""

from __future__ import annotations

from pathlib import Path

from omnimanip_cli.artifacts.io import sha256_file
from omnimanip_cli.artifacts.models import ManifestArtifact
from omnimanip_cli.artifacts.store import read_artifact, write_artifact
from omnimanip_cli.errors import BadInputError

IGNORED_PREFIXES = (".",)  # temp files, staging folders, the lock


class RunDir:
    def __init__(self, root: Path) -> None:
        self.root = Path(root)

    # ---------------------------------------------------------------- paths
    @property
    def observation(self) -> Path:
        return self.root / "observation"

    @property
    def manifest_path(self) -> Path:
        return self.root / "manifest.json"

    @property
    def config_path(self) -> Path:
        return self.root / "config.yaml"

    @property
    def reasoner_dir(self) -> Path:
        return self.root / "reasoner"

    @property
    def sim_dir(self) -> Path:
        return self.root / "sim"

    @property
    def recording_path(self) -> Path:
        return self.root / "recording.rrd"

    @property
    def stamps_dir(self) -> Path:
        return self.root / ".stamps"

    def stage_dir(self, stage: str) -> Path:
        return self.root / stage

    def staging_dir(self, stage: str) -> Path:
        return self.root / f".staging-{stage}"

    def rel(self, path: Path) -> str:
        return Path(path).relative_to(self.root).as_posix()

    # ---------------------------------------------------------------- checks
    def require_observation(self) -> None:
        if not (self.observation / "task.json").is_file():
            raise BadInputError(self.observation / "task.json",
                                "no observation in this run directory (use `omnimanip init` or "
                                "`omnimanip sim capture`, or `omnimanip run OBS_DIR --out RUN`)")

    # ---------------------------------------------------------------- hashing
    def hash_tree(self, folder: Path) -> dict[str, str]:
        """sha256 of every file below ``folder`` (hidden files skipped), keyed by run-relative path."""
        out: dict[str, str] = {}
        if not folder.is_dir():
            return out
        for p in sorted(folder.rglob("*")):
            if p.is_file() and not any(part.startswith(IGNORED_PREFIXES) for part in p.relative_to(folder).parts):
                out[self.rel(p)] = sha256_file(p)
        return out

    # ---------------------------------------------------------------- manifest
    def read_manifest(self) -> ManifestArtifact:
        if not self.manifest_path.exists():
            return ManifestArtifact()
        return read_artifact(self.manifest_path, ManifestArtifact)

    def write_manifest(self, manifest: ManifestArtifact) -> None:
        write_artifact(self.manifest_path, manifest)
