"""What ``studio serve`` runs with: the session's and the server's settings as dataclasses. The
command line is built from them (``studio/cli.py``): each field is an option, its comment the
help, so a setting is declared once. Light to import: no simulator, no server.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from studio.errors import StudioError
from studio.paths import DataRoot

DEFAULT_ROBOT = "h1_inspire"
DEFAULT_SCENE = "can_sorting"


@dataclass(frozen=True)
class SessionConfig:
    """The robot, its scene, its camera feed and where recordings go."""

    robot: str = DEFAULT_ROBOT
    """Built-in robot name or a folder with robot.xml + robot.toml."""
    scene: str = DEFAULT_SCENE
    """Scene name or path."""
    width: int = 640
    """Camera width per eye (px)."""
    height: int = 480
    """Camera height per eye (px)."""
    render_rate: float = 30.0
    """Camera rate (Hz)."""
    rate: float = 60.0
    """Control loop rate (Hz)."""
    realtime: bool = False
    """Run the control loop thread SCHED_FIFO where the process may (root, CAP_SYS_NICE, an rtprio limit): no other thread then delays a tick."""
    jpeg_quality: int = 75
    """Feed JPEG quality (1..100)."""
    eye_markers: bool = False
    """Paint a red square into the left image and a blue one into the right (is each eye shown its own?)."""
    dataset: str | None = None
    """Where recordings go (default <data-root>/<robot>-<scene>; appended to if it exists)."""
    task: str | None = None
    """The task name stored with each episode (default: the scene's name)."""
    data_root: str | None = None
    """Every dataset the UI or the API names must be in it (default: --dataset's folder, or ./datasets)."""

    def __post_init__(self) -> None:
        if not (16 <= self.width <= 4096 and 16 <= self.height <= 4096):
            raise StudioError(f"render size {self.width}x{self.height} must be within 16..4096")
        if not (1 <= self.jpeg_quality <= 100):
            raise StudioError(f"jpeg quality {self.jpeg_quality} must be within 1..100")
        if self.dataset and self.data_root and not DataRoot(self.data_root).holds(self.dataset):
            raise StudioError(f"dataset {self.dataset} is not under the data root {self.data_root}")

    @property
    def scene_name(self) -> str:
        return Path(str(self.scene)).stem if str(self.scene).endswith(".xml") else Path(str(self.scene)).name

    def dataset_root(self) -> DataRoot:
        """Where the datasets clients name may live: ``data_root``, ``dataset``'s parent, or ./datasets."""
        if self.data_root:
            return DataRoot(self.data_root)
        if self.dataset:
            return DataRoot(Path(self.dataset).expanduser().resolve().parent)
        return DataRoot(Path.cwd() / "datasets")

    def dataset_path(self) -> Path:
        """Where recordings go: ``dataset``, or <data root>/<robot>-<scene>."""
        if self.dataset:
            return Path(self.dataset).expanduser()
        return self.dataset_root().root / f"{Path(self.robot).name}-{self.scene_name}"


@dataclass(frozen=True)
class ServeConfig:
    """Where the studio listens, and what its panels start with."""

    host: str = "127.0.0.1"
    """Address to bind; one beyond loopback needs --lan (plain HTTP without a token is refused)."""
    port: int = 8012
    """The public port."""
    lan: bool = False
    """Serve HTTPS on the LAN with a generated local CA and one-time pairing codes (headsets)."""
    look_gain: float = 0.004
    """Neck radians per pixel dragged on the feed."""
    config_dir: Path | None = None
    """Where the local CA and certificates live (default: $STUDIO_HOME, or the platform's config folder)."""
    replay: int | None = None
    """Open this episode of the dataset in the replay panel at start."""
    policies: Path = Path("policies")
    """Where the policy panel finds checkpoints (folders with last.pt, or .pt files) and trains new ones."""
    ice_server: tuple[str, ...] = ()
    """STUN or TURN servers for the headsets' WebRTC (stun:HOST[:PORT],
    turn:USER:PASSWORD@HOST[:PORT]); none: host candidates only. README: "Between two cities"."""
    rtc_copies: Literal["auto", "on", "off"] = "auto"
    """Send each WebRTC video packet twice: auto while the receiver reports a lossy link (a lost
    packet costs its frame a round trip), on, or off."""
