"""Losses of Eq 4.1 and 4.2."""
import tensorflow as tf


def transition_loss(states, delta, next_states):
    """Eq 4.1: MSE between `s_t + T(s_t, a_t)` and `s_{t+1}`, averaged over every coordinate."""
    return tf.reduce_mean(tf.square(states + delta - next_states))


def reward_loss(predicted_rewards, rewards):
    """Eq 4.2: MSE between `R(s_t, a_t)` and `r_{t+1}`."""
    return tf.reduce_mean(tf.square(predicted_rewards - rewards))

