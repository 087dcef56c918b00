"""Errors of the reasoner. All are StageFailed (exit code 1): the stage ran and could not get an answer."""

from __future__ import annotations

from omnimanip_cli.errors import NotBuiltError, StageFailed


class ReasonerError(StageFailed):
    """The reasoner could not answer (endpoint down, timeout, refused request, ...)."""


class MalformedAnswer(ReasonerError):
    """The answer did not parse or failed validation, also after the one repair request."""


ParseError = MalformedAnswer  # the name the tracker uses


class ReasonerTimeout(ReasonerError):
    """No answer within the configured timeout, after the bounded retries."""


class NotBuiltReasonerError(ReasonerError, NotBuiltError):
    """A question this backend does not answer yet; the message names what is missing."""


class ReplayMiss(ReasonerError):
    """The replay directory holds no record for this request; the message names the request hash."""

    def __init__(self, key: str, question: str, replay_dir: str) -> None:
        self.key = key
        super().__init__(f"replay: no recorded answer for {question} request {key} in {replay_dir}")


class UnknownInstruction(ReasonerError):
    """The rules backend cannot parse the instruction; the message lists the actions and objects it knows."""


class ObjectNotFound(ReasonerError):
    """An object named by the instruction matches no instance in the scene."""

    def __init__(self, noun: str, message: str) -> None:
        self.noun = noun
        super().__init__(message)
