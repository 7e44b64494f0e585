"""The HSGM agent: perception -> mapping -> decision -> control, with subtasks and backtracking."""

from hsgm.agent.agent import AgentTask, HSGMAgent
from hsgm.agent.config import AgentConfig, agent_config_for
from hsgm.agent.records import DecisionRecord, StepRecord

__all__ = ["AgentConfig", "AgentTask", "DecisionRecord", "HSGMAgent", "StepRecord", "agent_config_for"]
