"""Motion recognition from pad features (§5, eqs. 1-2): quiet model, onset search, label, monitoring.

Given a database of pad-rate feature streams with labelled segments, decide
online -- one pad frame at a time, with ``k`` frames of look-ahead -- when the
user starts an action, which database action it is, how fast the user
performs it (timewarp) and when it ends. One module per concept of §5:

=====================  ================================================================
:mod:`.params`         :class:`RecognitionParams` and its groups; :meth:`RecognitionParams.paper`
:mod:`.takes`          :class:`LabelledFeatures`, a database take as the recognizer sees it
:mod:`.activity`       eq. 1, quiet standing ``N(mu, sigma^2)``, the activity score and threshold
:mod:`.windows`        windows, hat weights, eq. 2, onset templates and their tempo variants
:mod:`.label`          choosing a label among the templates; the label-stage interface
:mod:`.model`          :class:`RecognitionModel` and :func:`build_model`
:mod:`.events`         :class:`Event`, the recognizer's decisions
:mod:`.state`          :class:`RecognizerState` (buffered frames, :class:`Playback`)
:mod:`.monitor`        a playing action: ``D / (s_i + s_i')``, timewarp, re-search, end
:mod:`.onset`          the onset search (aligned, deferred, COP pre-filter), the decision while idle
:mod:`.stream`         :func:`initial_state`, :func:`step`, :func:`finish`, :func:`recognize`
=====================  ================================================================

The design notes (the paper's §5 in the project's words) are in
``docs/recognition.md``; each choice beyond the paper, with its measured
effect, in ``docs/decisions.md``.
"""

from .activity import QuietModel, activity_score, activity_threshold, database_variance, mahalanobis_sq, quiet_model
from .events import DECISION_KINDS, EVENT_KINDS, Event
from .label import (LabelDecision, LabelQuery, LabelStage, NearestTemplateLabel, label_scores,
                    resolve_template)
from .model import RecognitionModel, build_model
from .params import ActivityParams, LabelParams, MonitorParams, OnsetParams, RecognitionParams, WarpParams
from .state import Playback, RecognizerState
from .stream import finish, initial_state, recognize, step
from .takes import LabelledFeatures
from .windows import (OnsetTemplate, feature_window, feature_windows, hat_weights, onset_frame, onset_templates,
                      quiet_template, tempo_variant, window_distance)

__all__ = [
    "RecognitionParams",
    "ActivityParams",
    "OnsetParams",
    "LabelParams",
    "MonitorParams",
    "WarpParams",
    "LabelledFeatures",
    "QuietModel",
    "OnsetTemplate",
    "RecognitionModel",
    "Event",
    "RecognizerState",
    "Playback",
    "EVENT_KINDS",
    "DECISION_KINDS",
    "LabelStage",
    "LabelQuery",
    "LabelDecision",
    "NearestTemplateLabel",
    "resolve_template",
    "mahalanobis_sq",
    "database_variance",
    "activity_threshold",
    "quiet_model",
    "activity_score",
    "hat_weights",
    "label_scores",
    "feature_window",
    "feature_windows",
    "window_distance",
    "quiet_template",
    "onset_frame",
    "onset_templates",
    "tempo_variant",
    "build_model",
    "initial_state",
    "step",
    "finish",
    "recognize",
]
